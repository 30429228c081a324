"""The run's physical and numerical constants as one typed tuple of scalars, the form numba takes.

Names become integer codes here and only here: `models.py` and the app pick variants by name from
the registries (`EOS`, `PRESSURE_FORMS`, ...); the compiled loops see the codes.
"""

from typing import NamedTuple

EOS = {"ideal_gas": 0, "tait": 1}
# The kernels' shapes (kernels.py): Müller's poly6/spiky, or Wendland's C2 for W and ∇W alike.
KERNEL_SHAPES = {"muller": 0, "wendland": 1}
PRESSURE_FORMS = {"muller": 0, "momentum": 1}
# standard: the pressure form and Morris's sum as they are; corrected: terms/correction.py in the
# bulk (pressure gradient, divergence, Laplacian); laplacian: its viscous Laplacian alone;
# divergence: the continuity equation's divergence alone; divergence_laplacian: both of those (the
# pressure gradient standard).
OPERATORS = {"standard": 0, "corrected": 1, "laplacian": 2, "divergence": 3, "divergence_laplacian": 4}
# The artificial viscosity's share (terms/artificial_viscosity.py): all of α, or what the physical
# viscosity leaves (viscous).
AV_SWITCHES = {"none": 0, "viscous": 1}
VISCOSITY_FORMS = {"none": 0, "muller": 1, "morris": 2}
DENSITY_FORMS = {"summation": 0, "continuity": 1}
INTEGRATORS = {"paper": 0, "symplectic_euler": 1, "leapfrog": 2, "verlet": 3}
BOUNDARIES = {"clamp_damp": 0, "wall_particles": 1}
TIMESTEPS = {"fixed": 0, "adaptive": 1}

# Why a run stopped early; 0 means it did not.
STATUS_REASONS = {
    0: "ok",
    1: "non-finite position, velocity or density",
    2: "runaway speed",
    3: "compression (rho - rho0)/rho0 above the threshold",
    4: "fluid particle left the domain",
    5: "time step collapsed below dt_min",
    6: "kinetic energy above guard_energy x the energy put in (runaway)",
}


def code(registry: dict, key: str, value: str) -> int:
    """The integer code of `value` in `registry`, or a ValueError naming key, value and choices."""
    try:
        return registry[value]
    except KeyError:
        raise ValueError(f"{key}: unknown value {value!r}; allowed: {sorted(registry)}") from None


class Params(NamedTuple):
    """Every constant a step needs (SI units for `wcsph`; the report's units for `paper`)."""

    h: float  # kernel support radius (m)
    dx: float  # particle spacing (m)
    cw: float  # poly6 coefficient (see kernels.py)
    cg: float  # spiky gradient coefficient
    cl: float  # viscosity Laplacian coefficient
    kernel_shape: int  # KERNEL_SHAPES code: which shapes cw and cg belong to
    rho0: float  # rest density (kg/m³)
    gx: float  # gravity (m/s²)
    gy: float
    ramp_time: float  # gravity eased in over this time (s): g · ½(sin((t/ramp − ½)π) + 1); 0: at once
    eos: int  # EOS code
    k_gas: float  # ideal-gas constant k in p = k(ρ − ρ0) (Pa·m³/kg)
    c0: float  # Tait sound speed (m/s)
    gamma: float  # Tait exponent
    clamp_pressure: bool  # p ≥ 0
    pressure_form: int
    viscosity_form: int
    mu: float  # dynamic viscosity (Pa·s); 0 skips the viscous term
    density_form: int
    wall_repulsion: float  # short-range wall contact force, K / c0² (0 skips it)
    av_alpha: float  # Monaghan artificial viscosity α as applied (0 skips it; models.params: model.av_switch)
    delta: float  # δ-SPH density diffusion coefficient (continuity form only; 0 skips it)
    delta_hydrostatic: float  # 1: δ-SPH less the hydrostatic density difference (terms/density_diffusion.py); 0: without
    delta_gradient: float  # 1: δ-SPH less the renormalised density gradients (Antuono et al. 2010); 0: without
    operators: int  # OPERATORS code
    forcing: int  # terms/forcing.py FORCINGS code: a manufactured solution's source (0: none)
    forcing_u: float  # its velocity scale U (m/s)
    forcing_p: float  # its pressure scale P (Pa)
    forcing_l: float  # its box length L (m)
    shifting: float  # particle shifting coefficient A of D = A ĥ |v|max dt (terms/shifting.py; 0 skips it)
    integrator: int
    boundary: int
    no_slip: bool  # wall particles: ghost velocity mirrored (no-slip) or copied (free slip)
    wall_damp: float  # clamp_damp: fraction of normal speed kept on a side wall
    floor_damp: float  # clamp_damp: fraction of normal speed kept on the floor
    v_max: float  # clamp_damp: speed cap (m/s); 0 disables it
    velocity_damp: float  # clamp_damp: factor applied to a speed above v_max
    xmin: float  # domain (m)
    xmax: float
    ymin: float
    ymax: float
    periodic_x: bool
    periodic_y: bool
    timestep: int
    dt: float  # fixed step, or the first step of an adaptive run (s)
    cfl: float  # dt_cfl = cfl · h / (c + v_max)
    visc_number: float  # dt_visc = visc_number · h² / ν
    force_number: float  # dt_force = force_number · sqrt(h / |a|_max)
    safety: float  # adaptive dt = safety · min(limits)
    dt_min: float  # an adaptive step below this is a divergence (s)
    guard_speed: float  # a fluid speed above this is a divergence (m/s)
    guard_density: float  # max (ρ − ρ0)/ρ0 above this is a divergence; ≤ 0 disables it
    guard_energy: float  # kinetic energy above this × the mechanical energy put in is a divergence; ≤ 0 disables it
    guard_margin: float  # how far outside the domain a fluid particle may be before it counts (m)
    reorder_every: int  # steps between reorderings of the arrays by cell
