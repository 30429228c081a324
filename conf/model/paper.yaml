# The report's Table 1 and Algorithm 1, as mended (sphsweep/core/models.py gives each
# reinterpretation). Every value the model runs with is here (see conf/model/wcsph.yaml);
# tests/unit/test_model_presets.py holds this file equal to the core's preset `MODELS["paper"]`.
name: paper
kernel: muller2d            # poly6 / spiky / viscosity with 2D constants (report3d: the printed 3D ones)
eos: ideal_gas              # p = k (rho - rho0)
density: summation
pressure: muller            # (p_i + p_j)/(2 rho_j)
viscosity_form: muller
integrator: paper           # the report's position scheme
boundary: clamp_damp        # walls clamp and damp
timestep: adaptive          # the report gives none
h_over_dx: 1.75             # Table 1: neighbour radius 1.75 x spacing, taken as the support radius
length_scale: 5.0           # Table 1: width 5
rho0: 1.0                   # Table 1
gravity: 0.00981            # Table 1: -9.81/1000
gas_k: 0.005                # Table 1: k = width/1000
c0_factor: 10.0             # Tait only (unused)
gamma: 7.0                  # Tait only (unused)
clamp_pressure: false
wall_repulsion: 0.0
av_alpha: 0.0
av_switch: none
delta: 0.0
delta_hydrostatic: false
delta_gradient: false
shifting: 0.0
operators: standard
no_slip: true
wall_damp: 0.09             # Table 1
floor_damp: 0.05            # Table 1
v_max: 2.0                  # Table 1
velocity_damp: 0.5          # Table 1
dt: 0.0
cfl: 0.125
visc_number: 0.0625         # half the measured edge of the paper dam at mu = 2.5
force_number: 0.177
safety: 1.0
guard_speed_factor: 10.0    # 10 x V_max
guard_density: 50.0         # the ideal gas compresses several-fold under its own weight
guard_density_mach: 3.0     # Tait only (unused)
guard_energy: 2.0
reorder_every: 20
