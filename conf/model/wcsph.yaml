# Weakly compressible SPH in SI units: Tait (c0 = 10 x the largest expected speed), continuity
# density with delta-SPH, momentum-conserving pressure, Morris laminar viscosity, Stormer-Verlet,
# adaptive dt, Adami wall particles. Every value the model runs with is here, so
# `python -m sphsweep +scenario=dam --cfg job` prints the model that will run and every case's
# .hydra/config.yaml and diagnostics.nc carry it. Any key can be set on the command line
# (model.safety=0.5). Types and ranges: sphsweep/app/config.py (ModelConfig); what each value
# means and why it was chosen: sphsweep/core/models.py (Model). tests/unit/test_model_presets.py
# holds this file equal to the core's preset `MODELS["wcsph"]`.
name: wcsph                 # the preset these values start from (model=NAME picks it)
kernel: wendland2d          # wendland2d | muller2d | report3d
eos: tait                   # tait | ideal_gas
density: continuity         # continuity | summation
pressure: momentum          # momentum (p/rho^2) | muller ((p_i + p_j)/(2 rho_j))
viscosity_form: morris      # morris | muller
integrator: verlet          # verlet | leapfrog | symplectic_euler | paper
boundary: wall_particles    # wall_particles | clamp_damp
timestep: adaptive          # adaptive | fixed
h_over_dx: 3.0              # kernel support radius / particle spacing
length_scale: 1.0           # the scenes' reference length L (m)
rho0: 1000.0                # rest density (kg m-3)
gravity: 9.81               # m s-2
gas_k: 0.0                  # ideal-gas stiffness k (unused by tait)
c0_factor: 10.0             # Tait sound speed c0 = c0_factor x the scene's expected speed
gamma: 7.0                  # Tait exponent
clamp_pressure: false       # true: no negative pressure (off: models.py, why)
wall_repulsion: 0.1         # wall contact force K / c0^2
av_alpha: 0.02              # Monaghan artificial viscosity alpha
av_switch: viscous          # none | viscous: the artificial viscosity adds only what the fluid's own viscosity leaves (terms/artificial_viscosity.py)
delta: 0.1                  # delta-SPH density diffusion
delta_hydrostatic: false    # delta-SPH leaves the hydrostatic density difference alone (Fourtakis 2019); terms/density_diffusion.py
delta_gradient: true        # delta-SPH less the renormalised density gradients (Antuono 2010; needs delta_hydrostatic: false); terms/density_diffusion.py
shifting: 2.0               # particle shifting A (delta+-SPH's 2; 0 = off; terms/shifting.py)
operators: divergence_laplacian  # standard | corrected (bulk pressure gradient, divergence, Laplacian) | laplacian (the Laplacian alone) | divergence (the continuity's divergence alone) | divergence_laplacian (both of the last two); terms/correction.py
no_slip: true               # wall particles carry the mirrored velocity
wall_damp: 0.0              # clamp_damp only
floor_damp: 0.0             # clamp_damp only
v_max: 0.0                  # speed cap (m s-1), 0 = none
velocity_damp: 1.0          # clamp_damp only
dt: 0.0                     # fixed step (s); with timestep=adaptive only the first guess (0: derived)
cfl: 0.5                    # CFL limit: dt <= cfl h / (c + |v|max), h the support radius (4 x PySPH's)
visc_number: 0.03125        # viscous limit: dt <= visc_number h^2 / nu, nu = mu / rho0
force_number: 0.177         # force limit: dt <= force_number sqrt(h / |a|max)
safety: 1.0                 # factor on the adaptive step
guard_speed_factor: 1.0     # divergence guard: speed above this x c0
guard_density: 0.3          # divergence guard: compression (rho - rho0)/rho0 above this
guard_density_mach: 3.0     # ... and at least this x the expected Mach number
guard_energy: 2.0           # divergence guard: kinetic energy above this x the energy put in
reorder_every: 20           # steps between re-sorting particles by cell
