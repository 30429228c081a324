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
    "density_error_bulk_p99": ("99th percentile of |rho - rho0|/rho0 over the bulk: fluid particles "
                               "with at least 80 % of a lattice's neighbours within h", "1"),
    "bulk_fraction": ("fraction of fluid particles in the bulk (at least 80 % of a lattice's "
                      "neighbours within h)", "1"),
    "spray_fraction": ("fraction of fluid particles in spray (under 25 % of a lattice's "
                       "neighbours within h)", "1"),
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
    "pool_height": ("pool depth: median over 2 dx wide columns of the top of the fluid standing on the floor (no gap over 2 dx), plus dx/2", "m"),
    # Validation scenes' error measures (scenes/<name>.py defines each); a third entry names the
    # dimension of an array-valued one (its coordinate is in Case.coords).
    "front_error": ("relative error of Z/a against Martin & Moyce (1952) at this T", "1"),
    "hydrostatic_error_max": ("max over probes of |p - p_exact| / (rho0 g H)", "1"),
    "hydrostatic_error_mean": ("mean over probes of |p - p_exact| / (rho0 g H)", "1"),
    "pressure_probe": ("SPH-interpolated pressure at the probe", "Pa", "probe_depth"),
    "pressure_exact": ("pressure at the probe of the model's fluid at rest: dp/dy = -rho(p) g(t), "
                       "the column's weight at the floor", "Pa", "probe_depth"),
    "pressure_incompressible": ("incompressible hydrostatic pressure rho0 g(t) (H - y) at the probe", "Pa",
                                "probe_depth"),
    "ke_ratio_error": ("relative error of KE/KE(0) against exp(2bt)", "1"),
    "umax_error": ("relative error of max|u| against U exp(bt)", "1"),
    "velocity_l1_error": ("mean |u - u_exact| over the mean |u_exact|", "1"),
    "pressure_l1_error": ("mean |p - p_exact - offset| over the pressure scale P", "1"),
    "pressure_offset": ("mean of p - p_exact over the pressure scale P (the density level's drift)", "1"),
    "t_scaled": ("time in the scene's own unit (L/U for taylor_green and mms, L^2/nu for poiseuille)", "1"),
    "velocity_profile": ("SPH-interpolated x velocity, averaged along x", "m s-1", "profile_y"),
    "velocity_profile_exact": ("start-up series solution u(y, t)", "m s-1", "profile_y"),
    "profile_error": ("max over heights of |u - u_exact| / u_max", "1"),
}

# Scalar summaries a validation scene writes as attributes of its diagnostics.nc (and the sweep
# gathers as variables). `error` is each scene's headline measure, named by `error_name`.
SUMMARIES = {
    "error": "the scene's headline error (see error_name)",
    "front_error_mean": "mean |relative error| of Z/a at the data points with T <= 3",
    "front_error_max": "max |relative error| of Z/a at the data points with T <= 3",
    "front_error_mean_all": "mean |relative error| of Z/a over every data point the tank allows",
    "front_error_max_all": "max |relative error| of Z/a over every data point the tank allows",
    "hydrostatic_error_max": "max over probes of the error of the pressure averaged over the last quarter, over rho0 g H",
    "hydrostatic_error_mean": "mean over probes of the error of the pressure averaged over the last quarter, over rho0 g H",
    "hydrostatic_error_incompressible_max": "hydrostatic_error_max against rho0 g (H - y), the incompressible pressure",
    "hydrostatic_error_instant_max": "largest instantaneous probe error in the last quarter, over rho0 g H",
    "hydrostatic_ringing": "largest standard deviation of a probe's pressure in the last quarter, over rho0 g H",
    "hydrostatic_drift": "signed largest change of a probe's error over rho0 g H from the third quarter of the run to the last, per sqrt(L/g)",
    "ke_decay_rate": "least-squares decay rate of the kinetic energy (U/L)",
    "ke_decay_rate_exact": "16 pi^2 / Re (U/L)",
    "ke_decay_rate_error": "|ke_decay_rate / exact - 1|",
    "umax_decay_rate": "least-squares decay rate of max|u| (U/L)",
    "umax_decay_rate_exact": "8 pi^2 / Re (U/L)",
    "umax_decay_rate_error": "|umax_decay_rate / exact - 1|",
    "velocity_l1_error_max": "largest L1 velocity error over the run",
    "velocity_l1_error_end": "L1 velocity error at the end, over the mean exact speed",
    "pressure_l1_error_end": "L1 pressure error at the end, over the pressure scale P",
    "pressure_l1_error_max": "largest L1 pressure error over the run, over P",
    "profile_error_steady": "L-infinity profile error over u_max at the end (steady)",
    "profile_error_startup": "largest L-infinity profile error at t = 0.02, 0.05, 0.1, 0.2 L^2/nu",
    "u_centre_ratio": "centre-line speed at the end over u_max",
}

SCENE_VARIABLES = {
    "front": ("front_position", "front_z_over_a", "t_nondim"),
    "column_height": ("column_height", "column_h_over_2a"),
    "pool_height": ("pool_height",),
}


def sph_interpolate(st: Particles, points: np.ndarray, values: np.ndarray, h: float,
                    domain=None) -> np.ndarray:
    """Shepard-normalised SPH interpolation of a particle field at probe points.

        f(x) = Σ_j V_j f_j W(x − x_j) / Σ_j V_j W(x − x_j),   V_j = m_j / ρ_j,  W = poly6

    over the active fluid and the wall particles (whose pressure and ghost velocity are Adami's
    extrapolations, made to be interpolated through). points (P, 2) m; values (N,) or (N, k);
    returns (P,) or (P, k), NaN where no particle lies within h. Minimum image on periodic axes
    of `domain`. The normalisation makes the kernel constant irrelevant and keeps a linear field
    exact to first order near a free surface (docs/references.md §5: probes, not raw particle
    values).
    """
    use = st.active
    x = st.x[use]
    vol = st.mass[use] / st.rho[use]
    f = np.asarray(values)[use]
    d = points[:, None, :] - x[None, :, :]
    if domain is not None:
        if domain.periodic_x:
            d[..., 0] -= domain.lx * np.round(d[..., 0] / domain.lx)
        if domain.periodic_y:
            d[..., 1] -= domain.ly * np.round(d[..., 1] / domain.ly)
    q = np.clip(h * h - (d * d).sum(-1), 0.0, None) ** 3 * vol[None, :]
    norm = q.sum(1)
    with np.errstate(invalid="ignore", divide="ignore"):
        if f.ndim == 1:
            return np.where(norm > 0, (q @ f) / norm, np.nan)
        return np.where(norm[:, None] > 0, (q @ f) / norm[:, None], np.nan)


# A fluid particle is in the bulk with at least this share of a lattice's neighbours within h (its
# kernel support full up to a thinned fringe: a free-surface particle has about half), and in
# spray with under the second (isolated, or a thin jet's few neighbours).
BULK_SHARE = 0.8
SPRAY_SHARE = 0.25


def lattice_neighbours(h_over_dx: float) -> int:
    """Neighbours within h of a point of a square lattice of spacing dx, itself excluded
    (20 at h = 2.5 dx, 8 at 1.75 dx): a full kernel support at rest density."""
    n = int(math.ceil(h_over_dx))
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1))
    r2 = (i * i + j * j).astype(float)
    # r < h strictly, as the pair passes test it; a lattice point exactly at h (h = 2 dx) is out.
    return int(((r2 > 0) & (r2 < h_over_dx * h_over_dx - 1e-9)).sum())


def density_error_bulk(rho: np.ndarray, nnb: np.ndarray, rho0: float, full: int,
                       q: float = 99.0) -> tuple[float, float, float]:
    """(q-th percentile of |ρ − ρ0|/ρ0 over the bulk, bulk fraction, spray fraction) of the fluid.

    rho (N,) kg/m³ and nnb (N,) neighbour counts of the fluid particles; full: a full support's
    count (`lattice_neighbours`). The maximum over all particles is set by the spray, whose density
    is a few neighbours' sum (the Fig. 1 cases: max 0.5, bulk 99th percentile at the 1 % a Mach 0.1
    fluid should show); the percentile of the bulk is what says whether the fluid is
    incompressible enough. NaN for the percentile when no particle is in the bulk.
    """
    if rho.size == 0:
        return math.nan, 0.0, 0.0
    bulk = nnb >= BULK_SHARE * full
    spray = nnb < SPRAY_SHARE * full
    err = np.abs(rho[bulk] / rho0 - 1.0)
    p = float(np.percentile(err, q)) if err.size else math.nan
    return p, float(bulk.mean()), float(spray.mean())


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


def pool_height(x: np.ndarray, x0: float, y0: float, width: float, dx: float) -> float:
    """The pool's depth (m): over the tank's columns 2 dx wide, the median of the top of the fluid
    that stands on the floor, plus half a spacing; 0 where a column is dry.

    x (N, 2): the fluid's positions (m); x0, y0, width: the tank's left wall, floor and width (m);
    the depth is measured from y0. A column's
    fluid counts from the floor up to its first vertical gap wider than 2 dx, so a falling jet and
    flying splash above the pool are not the pool (the highest particle was: the Fig. 1 streams
    read their nozzle height, 0.6 m, while pouring), and the median over columns ignores the few a
    jet or a sheet climbing a wall stands in.
    """
    # Two spacings wide, so a disordered pool has about two particles a row in each column and no
    # gap over 2 dx inside it.
    if x.shape[0] == 0:
        return 0.0
    n = max(1, int(width / (2.0 * dx)))
    tops = np.zeros(n)
    col = np.clip(((x[:, 0] - x0) * (n / width)).astype(np.int64), 0, n - 1)
    order = np.lexsort((x[:, 1], col))
    col, y = col[order], x[order, 1]
    starts = np.flatnonzero(np.r_[True, col[1:] != col[:-1]])
    ends = np.r_[starts[1:], col.size]
    for s, e in zip(starts, ends):
        ys = y[s:e]
        # Standing on the floor: the column's lowest particle within 2 dx of it.
        if ys[0] - y0 > 2.0 * dx:
            continue
        gaps = np.flatnonzero(np.diff(ys) > 2.0 * dx)
        tops[col[s]] = (ys[gaps[0]] if gaps.size else ys[-1]) - y0 + 0.5 * dx
    return float(np.median(tops))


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
    p99, bulk, spray = density_error_bulk(rho, st.nnb[f], rho0,
                                          lattice_neighbours(case.params.h / case.params.dx))
    out.update(density_error_bulk_p99=p99, bulk_fraction=bulk, spray_fraction=spray)
    if "front" in case.diagnostics:
        a = case.info["column_width"]
        z = front_position(st, case.domain.xmin, dx)
        out.update(front_position=z, front_z_over_a=z / a,
                   t_nondim=solver.t * case.info["front_scale"])
    if "column_height" in case.diagnostics:
        hc = column_height(st, case.domain.xmin, dx)
        out.update(column_height=hc, column_h_over_2a=hc / case.info["column_height"])
    if "pool_height" in case.diagnostics:
        out.update(pool_height=pool_height(st.x[f], case.domain.xmin, case.domain.ymin, case.info["tank_width"], dx))
    if case.measure is not None:
        out.update(case.measure(solver, case, out))
    return out
