"""Hydrostatic tank: water at rest under gravity eased in from zero; pressure against the model's
own hydrostatic column and against ρ0 g (H − y).

About 3 s on 2 cores at the default 400 fluid particles (wcsph; 20 × 20, compiled), 2 min at 6,400.

Geometry in units of L: a tank `tank_width` wide holding water `depth` deep (both 0.5), walls 1.5
deep high; times in √(L/g). Gravity is eased in over `ramp` by ½(sin((t/t_ramp − ½)π) + 1)
(docs/references.md §5), starting from ρ0 everywhere, and the water then settles for the rest of
the run.

Pressure is measured by SPH interpolation (Shepard-normalised, diagnostics.sph_interpolate) at
probes on the tank's centre line at depths 0.1 H … 0.9 H below the initial surface, never from raw
particle values, and compared with the exact solution of the model's own equations: the column at
rest of its fluid (eos.column_pressure_np: dp/dy = −ρ(p) g(t) from the column's weight at the
floor, ρ0 g(t) H for wcsph whatever its compression; g(t) the eased gravity, H the initial depth). A weakly
compressible column is denser below, so it sits lower than ρ0 g (H − y) says: for wcsph
(c0 = 10 √(2 g H), Tait γ = 7) by 0.05–0.24 % of ρ0 g H from the deepest probe to the highest,
about what its discretisation error is at 40 × 40; `paper`'s soft ideal gas, by tens of per cent.
The incompressible pressure ρ0 g(t) (H − y), water's, is reported beside it.

Error measures (diagnostics.nc): `pressure_probe`, `pressure_exact` (the model's column),
`pressure_incompressible` (probe_depth), `hydrostatic_error_max` and `_mean` over the probes
relative to ρ0 g H at each output; summary attributes over the last quarter of the run (after the
ramp, the water at rest): `hydrostatic_error_max` and `_mean` of the pressure averaged over that
window (the accuracy target's measure; see `summarize` for why averaged),
`hydrostatic_error_incompressible_max` (the same against ρ0 g (H − y)),
`hydrostatic_error_instant_max` (the largest instantaneous error in it), `hydrostatic_ringing`
(the largest standard deviation of a probe's pressure in it, over ρ0 g H) and `hydrostatic_drift`
(the largest change of a probe's error from the third quarter of the run to the last, per
√(L/g): a measure a transient cannot pass; see `drift`).
"""

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..checks import ConfigError, at_least, positive
from ..core.eos import column_pressure_np
from ..core.integrators import gravity_at
from ..core.models import Model
from ..core.state import FLUID
from ..diagnostics import sph_interpolate
from .base import MAX_TANK, Case, estimated_spacing, lattice, size_estimate, spacing_for, tank_case


@dataclass(frozen=True)
class HydrostaticParameters:
    """Every parameter of the hydrostatic tank with its default (`scenario.<field>` on the
    command line). Lengths in units of L, times in √(L/g)."""

    n_particles: int = 400  # fluid particles (20 × 20); sets the spacing unless `spacing` is given
    spacing: Optional[float] = None  # particle spacing (model length unit); overrides n_particles
    depth: float = 0.5  # water depth H / L
    tank_width: float = 0.5  # / L
    ramp: float = 1.0  # gravity eased in from zero over this time / √(L/g)
    # / √(L/g). 8, so the last quarter, where the error is measured, is settled: at 4 the water
    # was still settling from the ramp (errors moving 0.2–0.4 % of ρ0 g H per √(L/g); measured).
    duration: float = 8.0
    output_every: float = 0.05  # / √(L/g)

    def check(self) -> None:
        """Refuse a tank too small or too large, or a ramp that leaves no time to settle."""
        positive("scenario.depth", self.depth)
        positive("scenario.tank_width", self.tank_width)
        for k in ("depth", "tank_width"):
            if getattr(self, k) > MAX_TANK:
                raise ConfigError(f"scenario.{k}", getattr(self, k), f"at most {MAX_TANK:g} (units of L)")
        at_least("scenario.ramp", self.ramp, 0.0)
        if not self.ramp < self.duration:
            raise ConfigError("scenario.ramp", self.ramp,
                              f"less than scenario.duration={self.duration} (the water must settle after it)")


PROBE_DEPTHS = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9])  # / H


def build(model: Model, mu: float, p: HydrostaticParameters) -> Case:
    """The hydrostatic tank for `model` at dynamic viscosity mu."""
    L, g = model.length_scale, model.gravity
    W = p.tank_width * L
    dx = spacing_for(p.n_particles, p.depth * p.tank_width * L * L, p.spacing, fit=W)
    H = dx * max(1, round(p.depth * L / dx))
    ts = math.sqrt(L / g)
    fluid = lattice(0.0, W, 0.0, H, dx)
    case = tank_case(
        "hydrostatic", model, mu, dx=dx, width=W, wall_height=3 * H, top=3 * H, fluid=fluid,
        fluid_depth=None, pool=0, expected_speed=math.sqrt(2 * g * H),
        end_time=p.duration * ts, output_every=p.output_every * ts,
        info=dict(depth=H, ramp_time=p.ramp * ts),
    )
    case.params = case.params._replace(ramp_time=p.ramp * ts)
    # The fluid's mass per unit floor area (kg/m², per m of depth in 2D): the floor carries its
    # weight. ρ0 H for wcsph; paper's masses (Müller's) make it 0.7 % more at 20 × 20.
    fl = case.particles.kind == FLUID
    case.info["column_mass"] = float(case.particles.mass[fl].sum()) / W
    probes = np.stack([np.full(PROBE_DEPTHS.size, 0.5 * W), H * (1.0 - PROBE_DEPTHS)], 1)
    case.coords = {"probe_depth": (PROBE_DEPTHS, "probe depth below the initial surface over H", "1")}
    case.measure = lambda solver, c, out: measure(solver, c, probes)
    case.summarize = summarize
    return case


def measure(solver, case: Case, probes: np.ndarray) -> dict:
    st = solver.state
    H, rho0, g = case.info["depth"], case.info["rho0"], case.info["g"]
    p = sph_interpolate(st, probes, st.p, case.params.h)
    # |g(t)|: the eased gravity the solver applies.
    gt = math.hypot(*gravity_at(case.params, solver.t))
    exact = column_pressure_np(probes[:, 1], case.info["column_mass"] * gt, gt, case.params)
    incompressible = rho0 * gt * (H - probes[:, 1])
    err = np.abs(p - exact) / (rho0 * g * H)
    return dict(pressure_probe=p, pressure_exact=exact, pressure_incompressible=incompressible,
                hydrostatic_error_max=float(np.nanmax(err)) if np.isfinite(err).any() else math.nan,
                hydrostatic_error_mean=float(np.nanmean(err)) if np.isfinite(err).any() else math.nan)


def summarize(times: np.ndarray, records: list[dict], case: Case) -> dict:
    """Errors of the pressure averaged over the last quarter of the run (after the ramp), and the
    largest instantaneous error in that window.

    The average is the hydrostatic pressure a gauge reads: a weakly compressible column keeps
    ringing with acoustic modes of period ~4H/c0 (0.064 s at the defaults; the window holds ten)
    that δ-SPH and the artificial viscosity damp the more slowly the finer the resolution (at
    1,600 particles their amplitude was still ~2 % of ρ0 g H at 4 √(L/g); measured). They are the
    model's artificial compressibility, not its hydrostatics, and are reported apart.
    """
    t = np.asarray(times)
    if t.size == 0:
        return {}
    late = (t >= 0.75 * case.end_time) & (t >= case.params.ramp_time)
    if not late.any():
        late = t == t.max()
    ref = case.info["rho0"] * case.info["g"] * case.info["depth"]
    probe = np.array([r["pressure_probe"] for r in records])
    exact = np.array([r["pressure_exact"] for r in records])
    p, e = probe[late], exact[late]
    w = np.array([r["pressure_incompressible"] for r in records])[late]
    avg = np.abs(np.nanmean(p, 0) - np.nanmean(e, 0)) / ref
    avg_w = np.abs(np.nanmean(p, 0) - np.nanmean(w, 0)) / ref
    inst = np.array([r["hydrostatic_error_max"] for r in records])[late]
    return dict(hydrostatic_error_max=float(np.nanmax(avg)), hydrostatic_error_mean=float(np.nanmean(avg)),
                hydrostatic_error_incompressible_max=float(np.nanmax(avg_w)),
                hydrostatic_error_instant_max=float(np.nanmax(inst)),
                hydrostatic_ringing=float(np.nanmax(np.nanstd(p, 0)) / ref),
                hydrostatic_drift=drift(t, (probe - exact) / ref, case),
                error=float(np.nanmax(avg)), error_name="hydrostatic_error_max")


def drift(t: np.ndarray, e: np.ndarray, case: Case) -> float:
    """How far the column's pressure still moves once settled: for each probe, the change of its
    error e = (p − p_exact)/(ρ0 g H) ((T, probes), at the output times t) from the third quarter
    of the run to the last (each averaged
    over its quarter, the ringing with it), over the time between the quarters' middles in
    √(L/g); the probe that moves most, signed (1 per √(L/g); NaN if a quarter lies in the ramp).

    An error measured at one time can be met by a transient: Molteni & Colagrossi's δ-SPH
    lowers a tank's floor pressure without end, its error passing through zero near 4 √(L/g)
    (docs/accuracy.md, "δ-SPH and the tank at rest"). A column at rest reads |drift| much less
    than its error per √(L/g).
    """
    ramp, end = case.params.ramp_time, case.end_time
    third = (t >= 0.5 * end) & (t < 0.75 * end) & (t >= ramp)
    last = (t >= 0.75 * end) & (t >= ramp)
    if third.sum() < 2 or last.sum() < 2:
        return math.nan
    change = np.nanmean(e[last], 0) - np.nanmean(e[third], 0)
    if not np.isfinite(change).any():
        return math.nan
    span = (t[last].mean() - t[third].mean()) / case.info["time_scale"]
    return float(change[np.nanargmax(np.abs(change))] / span)


def size(model: Model, p: HydrostaticParameters) -> dict:
    """The particles `build` will allocate (base.size_estimate), without building them."""
    L = model.length_scale
    area = p.depth * p.tank_width * L * L
    dx = estimated_spacing(p.n_particles, area, p.spacing)
    return size_estimate(dx, min(p.tank_width, p.depth) * L, area / dx**2,
                         (p.tank_width * L, 3 * p.depth * L), model)
