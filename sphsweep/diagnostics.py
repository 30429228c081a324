"""Diagnostics: pure functions from a solver's state to numbers (SI units for wcsph).

Each quantity has a CF-style long name and unit in `VARIABLES`; `sample` computes every one that
the scene asks for at one output time. Energies are per unit depth (J/m), like the 2D masses.
"""

import math

import numpy as np

from .core.state import Particles

# name: (long_name, units); scene-specific ones are computed only when the scene lists them.
VARIABLES = {
    "kinetic_energy": ("kinetic energy of the fluid per unit depth", "J m-1"),
    "potential_energy": ("gravitational potential energy of the fluid above the floor, per unit depth", "J m-1"),
    "density_mean": ("mean fluid density", "kg m-3"),
    "density_min": ("minimum fluid density", "kg m-3"),
    "density_max": ("maximum fluid density", "kg m-3"),
    "density_error_max": ("maximum relative density error max|rho - rho0|/rho0", "1"),
    "max_speed": ("maximum fluid speed", "m s-1"),
    "dt": ("time step in use", "s"),
    "n_active": ("number of active fluid particles", "1"),
    "mean_neighbours": ("mean number of neighbours within h per fluid particle", "1"),
    "wall_time": ("wall-clock time spent stepping since the start", "s"),
    "steps": ("time steps taken since the start", "1"),
    "front_position": ("surge front: distance of the foremost fluid particle from the back wall", "m"),
    "front_z_over_a": ("surge front over the initial column width, Z/a", "1"),
    "column_height": ("height of the fluid column at the back wall", "m"),
    "column_h_over_2a": ("column height at the back wall over the initial height, H/(2a)", "1"),
    "t_nondim": ("Martin & Moyce time T = t sqrt(2 g / a)", "1"),
    "pool_height": ("height of the highest fluid particle within the pool (below the nozzles)", "m"),
}

SCENE_VARIABLES = {
    "front": ("front_position", "front_z_over_a", "t_nondim"),
    "column_height": ("column_height", "column_h_over_2a"),
    "pool_height": ("pool_height",),
}


def kinetic_energy(st: Particles) -> float:
    """½ Σ m |v|² over active fluid (J/m)."""
    f = st.fluid
    return float(0.5 * (st.mass[f] * (st.v[f] ** 2).sum(1)).sum())


def potential_energy(st: Particles, g: float, floor: float = 0.0) -> float:
    """Σ m g (y − floor) over active fluid (J/m)."""
    f = st.fluid
    return float((st.mass[f] * g * (st.x[f, 1] - floor)).sum())


def front_position(st: Particles, x_wall: float, dx: float) -> float:
    """Surge front: largest distance from the back wall of a fluid particle touching the bed (m).

    Particles within 2 dx of the floor count as the bed layer; spray above it does not.
    """
    f = st.fluid & (st.x[:, 1] < 2.0 * dx)
    return float(st.x[f, 0].max() - x_wall + 0.5 * dx) if f.any() else math.nan


def column_height(st: Particles, x_wall: float, dx: float) -> float:
    """Height of the highest fluid particle within 2 dx of the back wall, plus half a spacing (m)."""
    f = st.fluid & (st.x[:, 0] - x_wall < 2.0 * dx)
    return float(st.x[f, 1].max() + 0.5 * dx) if f.any() else 0.0


def sample(solver, case) -> dict:
    """Every diagnostic of `case` at the solver's current time."""
    st = solver.state
    f = st.fluid
    rho0 = case.params.rho0
    g = case.info["g"]
    dx = case.info["dx"]
    rho = st.rho[f]
    out = dict(
        kinetic_energy=kinetic_energy(st),
        potential_energy=potential_energy(st, g),
        density_mean=float(rho.mean()) if rho.size else math.nan,
        density_min=float(rho.min()) if rho.size else math.nan,
        density_max=float(rho.max()) if rho.size else math.nan,
        density_error_max=float(np.abs(rho / rho0 - 1).max()) if rho.size else 0.0,
        max_speed=float(np.sqrt((st.v[f] ** 2).sum(1)).max()) if rho.size else 0.0,
        dt=float(solver.dt),
        n_active=int(f.sum()),
        mean_neighbours=float(st.nnb[f].mean()) if rho.size else 0.0,
        wall_time=float(solver.wall_s),
        steps=int(solver.step_count),
    )
    if "front" in case.diagnostics:
        a = case.info["column_width"]
        z = front_position(st, case.domain.xmin, dx)
        out.update(front_position=z, front_z_over_a=z / a,
                   t_nondim=solver.t * case.info["front_scale"])
    if "column_height" in case.diagnostics:
        hc = column_height(st, case.domain.xmin, dx)
        out.update(column_height=hc, column_h_over_2a=hc / case.info["column_height"])
    if "pool_height" in case.diagnostics:
        out.update(pool_height=float(st.x[f, 1].max() + 0.5 * dx) if rho.size else 0.0)
    return out
