"""The time step: fixed, or adaptive from the sound-speed (CFL), viscous and force limits.

    dt_cfl   = cfl · h / (c_max + |v|_max)        (Courant–Friedrichs–Lewy; Monaghan 1992)
    dt_visc  = visc_number · h² / ν,  ν = μ / ρ0  (explicit diffusion limit; Morris et al. 1997)
    dt_force = force_number · √(h / |a|_max)      (Monaghan 1989)
    dt       = safety · min(dt_cfl, dt_visc, dt_force)

with PySPH's numbers 0.25, 0.125, 0.25 (docs/references.md §4) restated for our h, the kernel's support
radius, which is twice the smoothing length PySPH's numbers refer to: cfl = 0.125,
visc_number = 0.03125, force_number = 0.177. With `leapfrog` the wcsph column at rest (the one of
tests/unit/test_solver.py, 3 √(L/g)) rings up to 6 × its settling noise at cfl = 0.25 and blows up
within 76 steps at 0.5; with `verlet` (wcsph's default) it stays at rest at 0.125, 0.25 and 0.5
alike (peak speed 0.029 of √(2gH) in each; measured). wcsph (`verlet`) takes cfl = 0.5, four times
PySPH's, from its stability map and accuracy ladders (models.Model.cfl); the paper model and the
leapfrog / symplectic_euler variants keep 0.125.

c_max is the EOS's sound speed at the largest compression of the fluid (eos.sound_speed_at): Tait's
c = c0 (ρ/ρ0)³ at γ = 7, so fluid compressed by 25 % (a jet that hits a wall at about a quarter
of c0: water hammer) carries sound at 1.95 c0, and a step set by c0 alone is twice the CFL number
it claims there. With it, a lone particle fired at a wall at 7.5 m/s (c0 = 31 m/s,
tests/unit/test_verlet.py) leaves at 0.993 × its speed at CFL 0.5, where c0 alone sent it back
0.2 % faster on average over contact phases (up to 0.6 %); over the stability map's cells it
takes 1.4 % more steps than c0 alone at c0_factor 10 (median; 4.7 % at 5), docs/stability.md.

Notes: a fixed dt above these limits is the commonest way to blow a run up after a change of
resolution or viscosity; the stability map (make stress; docs/stability.md) shows where the edge really is.
"""

import math

from .eos import sound_speed_at
from .jit import jit
from .params import TIMESTEPS

ADAPTIVE = TIMESTEPS["adaptive"]


@jit
def limits(vmax, amax, compression, prm):
    """(dt_cfl, dt_visc, dt_force) in s for the fastest speed vmax (m/s), the largest acceleration
    amax (m/s²) and the largest compression max (ρ − ρ0)/ρ0 of the fluid."""
    h = prm.h
    dt_cfl = prm.cfl * h / (sound_speed_at(compression, prm) + vmax)
    nu = prm.mu / prm.rho0
    dt_visc = prm.visc_number * h * h / nu if (nu > 0.0 and prm.viscosity_form != 0) else math.inf
    dt_force = prm.force_number * math.sqrt(h / amax) if amax > 0.0 else math.inf
    return dt_cfl, dt_visc, dt_force


@jit
def next_dt(vmax, amax, compression, prm):
    """The step to take next (s)."""
    if prm.timestep != ADAPTIVE:
        return prm.dt
    dt_cfl, dt_visc, dt_force = limits(vmax, amax, compression, prm)
    return prm.safety * min(dt_cfl, min(dt_visc, dt_force))


def limits_py(vmax: float, amax: float, prm, compression: float = 0.0) -> dict:
    """The three limits as a dict (s), for diagnostics and the stability map (at rest density
    unless a compression is given)."""
    c, v, f = limits(float(vmax), float(amax), float(compression), prm)
    return {"dt_cfl": c, "dt_visc": v, "dt_force": f}
