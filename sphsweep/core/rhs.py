"""The right-hand side of the SPH equations: grid → density → equation of state → walls → pair terms.

`make_rhs(sw)` compiles, for one `Switches` tuple, the function every integrator calls once a step:

    rhs(pa, g, cell_start, order, cell_of, prm, gx, gy, body, dt_rho) -> n_grid

1. the neighbour grid at the current positions, without the wall particles that no fluid can reach
   (neighbours.build_wet_grid: a scene's cost follows its wetted wall, not its tank);
2. ρ by summation (the summation form), or, for the `verlet` integrator (sw.split_rate), ρ advanced
   by dt_rho (s) with dρ/dt at the step's midpoint x − dt_rho/2 · v (the rate pass): the density
   half of the Störmer–Verlet step, taken before the pressure that depends on it;
3. p = p(ρ) (eos.py; in the density update's pass with the split rate); the wall particles'
   extrapolated states (boundary.wall_pressure);
4. the force pass (passes.pair_pass): a, and dρ/dt in the continuity form unless split off.

gx, gy (m/s²): the body force now; it enters the walls' hydrostatic correction always and a only if
`body` (the report's scheme moves particles by gravity itself and passes False).
"""

import functools
import math
from typing import NamedTuple

import numba

from .boundary import wall_pressure
from .eos import density, pressure, update_pressure
from .jit import jit, pjit
from .neighbours import build_grid, build_wet_grid
from .params import (BOUNDARIES, DENSITY_FORMS, INTEGRATORS, KERNEL_SHAPES, OPERATORS, PRESSURE_FORMS,
                     VISCOSITY_FORMS)
from .passes import DIFFUSION_GRADIENT, DIFFUSION_HYDROSTATIC, PairSwitches, density_summation, pair_pass
from .state import FLUID
from .terms.forcing import fields as mms_fields
from .terms.forcing import source_of as mms_source

INTEGRATOR_NAMES = {code: name for name, code in INTEGRATORS.items()}


class Switches(NamedTuple):
    """Everything that selects compiled code for a run (the rest of Params is read at run time)."""

    integrator: str  # a name in integrators.INTEGRATORS
    summation: bool  # density by summation (else the continuity form)
    walls: bool  # wall particles with extrapolated pressure (else the report's clamp and damp)
    split_rate: bool  # dρ/dt in its own midpoint pass (the `verlet` integrator)
    forces: PairSwitches  # the force pass
    rate: PairSwitches  # the rate pass (used with split_rate only)
    forcing: int = 0  # a manufactured solution's source (terms/forcing.py FORCINGS), 0: none


def switches(prm) -> Switches:
    """The switch tuple of a `Params`: the terms that are on (a zero coefficient is off)."""
    integrator = INTEGRATOR_NAMES[prm.integrator]
    continuity = prm.density_form == DENSITY_FORMS["continuity"]
    split = integrator == "verlet"
    # δ-SPH: 0 off, 1 Molteni & Colagrossi's, 2 less its hydrostatic part, 3 less the renormalised
    # density gradients (passes.PairSwitches).
    diffusion = ((DIFFUSION_GRADIENT if prm.delta_gradient > 0.0
                  else DIFFUSION_HYDROSTATIC if prm.delta_hydrostatic > 0.0 else 1)
                 if continuity and prm.delta > 0.0 else 0)
    periodic = bool(prm.periodic_x or prm.periodic_y)
    wendland = prm.kernel_shape == KERNEL_SHAPES["wendland"]
    viscosity = int(prm.viscosity_form) if prm.mu > 0.0 else 0
    corrected = int(prm.operators)
    # The continuity's divergence alone (model.operators=divergence) is corrected where the
    # continuity rate is computed: the rate pass with `verlet`, the force pass otherwise.
    # divergence_laplacian: the Laplacian in the force pass, the divergence where it is computed.
    divergence, laplacian, both = OPERATORS["divergence"], OPERATORS["laplacian"], OPERATORS["divergence_laplacian"]
    morris = viscosity == VISCOSITY_FORMS["morris"]
    corrected_rate = (corrected if corrected in (OPERATORS["corrected"], divergence)
                      else divergence if corrected == both else 0)
    if corrected in (divergence, both):
        in_forces = continuity and not split
        if corrected == both and morris:
            corrected = both if in_forces else laplacian
        else:
            corrected = divergence if in_forces else 0
    if corrected == laplacian and not morris:
        corrected = 0  # the corrected Laplacian alone: nothing to correct without Morris's sum
    return Switches(
        integrator=integrator,
        summation=not continuity,
        walls=prm.boundary == BOUNDARIES["wall_particles"],
        split_rate=split,
        forces=PairSwitches(
            accelerations=True,
            momentum=prm.pressure_form == PRESSURE_FORMS["momentum"],
            viscosity=viscosity,
            av=prm.av_alpha > 0.0,
            rep=prm.wall_repulsion > 0.0,
            continuity=continuity and not split,
            diffusion=0 if split else diffusion,
            periodic=periodic,
            wendland=wendland,
            shifting=prm.shifting > 0.0,
            corrected=corrected,
            # The divergence alone and δ-SPH's gradient form read the neighbours' Shepard sums of
            # this pass; shifting has the pass keep them anyway (one compiled variant fewer for
            # the default).
            surface=((corrected_rate == OPERATORS["divergence"] or diffusion == DIFFUSION_GRADIENT)
                     and not prm.shifting > 0.0),
        ),
        # Only what the rate pass computes is on, so that runs that differ in other terms share it.
        rate=PairSwitches(accelerations=False, momentum=False, viscosity=0, av=False, rep=False,
                          continuity=True, diffusion=diffusion if split else 0, periodic=periodic,
                          wendland=wendland, shifting=False,
                          corrected=corrected_rate),
        forcing=int(prm.forcing),
    )


@jit
def gravity_at(prm, t):
    """The body force at time t (s), (gx, gy) in m/s²: eased in over prm.ramp_time when set.

    The easing ½(sin((t/t_ramp − ½)π) + 1) starts and ends with zero slope, so a column at rest
    is loaded without a pressure wave (docs/references.md §5, hydrostatic tank).
    """
    if prm.ramp_time > 0.0 and t < prm.ramp_time:
        f = 0.5 * (math.sin((t / prm.ramp_time - 0.5) * math.pi) + 1.0)
        return f * prm.gx, f * prm.gy
    return prm.gx, prm.gy


@pjit
def advance_density(rho, drho, p, kind, active, dt, prm):
    """ρ += dt dρ/dt, then p = p(ρ) (eos.py), for the active fluid (rho, drho, p (N,) kg/m³,
    kg/m³/s, Pa; dt s): eos.update_pressure fused into the same pass over the particles (Tait's
    power is then computed per particle rather than in a vectorised loop: the last bits differ)."""
    for i in numba.prange(rho.shape[0]):
        if active[i] and kind[i] == FLUID:
            rho[i] += dt * drho[i]
            p[i] = pressure(rho[i], prm)


@pjit
def add_source(x, a, kind, active, prm, code):
    """a_i += S(x_i) of the manufactured solution `code` (terms/forcing.py) for the active fluid."""
    U, P, L = prm.forcing_u, prm.forcing_p, prm.forcing_l
    for i in numba.prange(x.shape[0]):
        if active[i] and kind[i] == FLUID:
            # The exact fields once: their pressure gives ρ, and the source is made of them.
            f = mms_fields(x[i, 0], x[i, 1], code, U, P, L)
            rho = density(f[2], prm)
            sx, sy = mms_source(f, prm.mu / rho, rho)
            a[i, 0] += sx
            a[i, 1] += sy


@functools.lru_cache(maxsize=None)
def make_rhs(sw: Switches):
    """The right-hand side compiled for `sw` (see the module docstring)."""
    forces = pair_pass(sw.forces)
    rate = pair_pass(sw.rate) if sw.split_rate else None
    summation = sw.summation
    walls = sw.walls
    split = sw.split_rate
    forcing = sw.forcing

    @jit
    def rhs(pa, g, cell_start, order, cell_of, prm, gx, gy, body, dt_rho):
        if walls:
            n_grid = build_wet_grid(pa.x, pa.active, pa.kind, g, cell_start, order, cell_of)
        else:
            n_grid = build_grid(pa.x, pa.active, g, cell_start, order, cell_of)
        if summation:
            density_summation(pa, g, cell_start, order, cell_of, n_grid, prm)
        if split:
            # The walls' densities are those of the last evaluation (they follow from the fluid's
            # pressure, which has not moved yet).
            # Gravity: δ-SPH's hydrostatic part (passes.pair_pass); the rate pass sets no a.
            rate(pa, g, cell_start, order, cell_of, n_grid, prm, gx, gy, 0.5 * dt_rho)
            advance_density(pa.rho, pa.drho, pa.p, pa.kind, pa.active, dt_rho, prm)
        else:
            update_pressure(pa.rho, pa.p, pa.kind, pa.active, prm)
        if walls:
            wall_pressure(pa, g, cell_start, order, cell_of, n_grid, prm, gx, gy)
        bx, by = (gx, gy) if body else (0.0, 0.0)
        forces(pa, g, cell_start, order, cell_of, n_grid, prm, bx, by, 0.0)
        if forcing:
            add_source(pa.x, pa.a, pa.kind, pa.active, prm, forcing)
        return n_grid

    return rhs
