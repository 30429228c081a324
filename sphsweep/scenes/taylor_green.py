"""Taylor–Green vortex: the decaying periodic vortex array, against its exact solution.

About 15 s on 2 cores at the default 2,500 particles (wcsph; 50 × 50, Re = 100, to t = 1 L/U).

On the periodic square [0, L]² (L = the model's length scale) with speed U = `speed` √(gL) and
ν = U L / Re (docs/references.md §5):

    u = −U e^{bt} cos(2πx/L) sin(2πy/L),  v = U e^{bt} sin(2πx/L) cos(2πy/L),  b = −8π²ν/L²
    p = −¼ ρ0 U² e^{2bt} (cos(4πx/L) + cos(4πy/L))

so max|u| decays as e^{bt} and the kinetic energy as e^{2bt} = e^{−16π² t/Re} (t in L/U). No
gravity. The particles start off a square lattice, each moved off its site by up to ± jitter · dx
(0.1 by default, seeded; 0: the lattice itself) with the exact velocity and the exact pressure
(their density from the model's inverse EOS, their mass ρ dx² so each holds one lattice cell).
The flow is closed and has no free surface, so the pressure clamp p ≥ 0 (a free-surface measure
against tensile clumping, models.py) would cut off the vortex cores' negative pressure: the scene
turns it off, and says so in its `info`. Times are in L/U.

Error measures (diagnostics.nc): `ke_ratio_error` (KE/KE(0) against e^{2bt}), `umax_error`
(max|u| against U e^{bt}), `velocity_l1_error` (mean |u − u_exact| over the mean exact |u|), all
relative, at each output. Summary attributes: `ke_decay_rate` and `umax_decay_rate` (least-squares
slopes of log KE and log max|u| over the run, in U/L), their exact values and relative errors
(`ke_decay_rate_error` is the accuracy target's measure), and the largest L1 error.
"""

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..checks import ConfigError, at_least, positive
from ..core.eos import density_np
from ..core.models import Model, params
from ..core.state import FLUID, Domain, Particles
from .base import Case, block, estimated_spacing, size_estimate, spacing_for


@dataclass(frozen=True)
class TaylorGreenParameters:
    """Every parameter of taylor_green with its default (`scenario.<field>` on the command
    line). Speeds in √(gL), times in L/U."""

    n_particles: int = 2500  # particles (50 × 50); sets the spacing unless `spacing` is given
    spacing: Optional[float] = None  # particle spacing (model length unit); overrides n_particles
    reynolds: float = 100.0  # U L / ν: sets μ when `viscosity` is not given
    speed: float = 0.1  # U / √(gL)
    duration: float = 1.0  # / (L/U)
    output_every: float = 0.02  # / (L/U)
    # Start off the lattice: each particle moved by up to ± jitter · dx along x and along y
    # (uniform, seeded, so a run is reproducible), the fields set at the moved positions; 0: the
    # square lattice. 0 ≤ jitter < 0.5. 0.1 by default since 2026-12-24: from the lattice itself the
    # strained lattice breaks up at the stagnation points at t = 0.1–0.2 L/U and loses ~5 % of the
    # kinetic energy at every resolution (docs/accuracy.md, "δ-SPH's gradient form by default"),
    # a property of that one arrangement, not of the scheme.
    jitter: float = 0.1
    seed: int = 1  # the jitter's random seed

    def check(self) -> None:
        """Refuse a Reynolds number or a speed ≤ 0, a jitter outside [0, 0.5)."""
        positive("scenario.reynolds", self.reynolds)
        positive("scenario.speed", self.speed)
        at_least("scenario.jitter", self.jitter, 0.0)
        if self.jitter >= 0.5:
            raise ConfigError("scenario.jitter", self.jitter, "a number in [0, 0.5) (particle spacings)")


def default_viscosity(model: Model, p: TaylorGreenParameters) -> float:
    """μ = ρ0 U L / Re (model units)."""
    L = model.length_scale
    return model.rho0 * p.speed * math.sqrt(model.gravity * L) * L / p.reynolds


def exact_velocity(x: np.ndarray, t: float, U: float, L: float, b: float) -> np.ndarray:
    """(M, 2) exact velocity at positions x (M, 2) and time t."""
    k = 2.0 * math.pi / L
    e = U * math.exp(b * t)
    return np.stack([-e * np.cos(k * x[:, 0]) * np.sin(k * x[:, 1]),
                     e * np.sin(k * x[:, 0]) * np.cos(k * x[:, 1])], 1)


def build(model: Model, mu: float, p: TaylorGreenParameters) -> Case:
    """The Taylor–Green case for `model` at dynamic viscosity mu (Re follows from mu if mu is given)."""
    L = model.length_scale
    U = p.speed * math.sqrt(model.gravity * L)
    nu = mu / model.rho0
    b = -8.0 * math.pi**2 * nu / (L * L)
    dx = spacing_for(p.n_particles, L * L, p.spacing, fit=L)
    n = int(round(L / dx))
    gx, gy = np.meshgrid((np.arange(n) + 0.5) * dx, (np.arange(n) + 0.5) * dx)
    x = np.stack([gx.ravel(), gy.ravel()], 1)
    if p.jitter > 0.0:
        # Within half a spacing of its lattice site, so the periodic box still holds each particle.
        x += p.jitter * dx * np.random.default_rng(p.seed).uniform(-1.0, 1.0, x.shape)
    domain = Domain(0.0, L, 0.0, L, periodic_x=True, periodic_y=True)
    closed = model.with_(clamp_pressure=False)
    prm = params(closed, dx=dx, mu=mu, domain=domain, expected_speed=U, gravity=(0.0, 0.0))
    # No gravity and no emitters: the energy guard's budget is the starting kinetic energy.
    k = 2.0 * math.pi / L
    p0 = -0.25 * model.rho0 * U * U * (np.cos(2 * k * x[:, 0]) + np.cos(2 * k * x[:, 1]))
    rho = density_np(p0, prm)
    parts = block(x, FLUID, rho, 0.0, v=exact_velocity(x, 0.0, U, L, b))
    parts.mass[:] = rho * dx * dx
    parts = Particles.concatenate(parts)
    t_unit = L / U
    info = dict(L=L, g=model.gravity, dx=dx, h=prm.h, c0=prm.c0, rho0=model.rho0, mu=mu,
                mass=float(parts.mass.mean()),
                ke0=0.5 * float((parts.mass * (parts.v**2).sum(1)).sum()), expected_speed=U, speed=U, reynolds=U * L / nu if nu > 0 else math.inf,
                decay_b=b, time_scale=t_unit, n_fluid=int(x.shape[0]), n_wall=0,
                scene_changes="clamp_pressure=False (closed flow, no free surface)")
    case = Case("taylor_green", parts, domain, prm, np.zeros((0, 10)), p.duration * t_unit,
                p.output_every * t_unit, info, (), [((0, 0), (L, 0)), ((L, 0), (L, L)),
                                                   ((L, L), (0, L)), ((0, L), (0, 0))])
    case.measure = measure
    case.summarize = summarize
    return case


def measure(solver, case: Case, out: dict) -> dict:
    """The errors at this output; out holds diagnostics.sample's (kinetic_energy, max_speed)."""
    st = solver.state
    f = st.fluid
    info = case.info
    U, L, b = info["speed"], info["L"], info["decay_b"]
    ue = exact_velocity(st.x[f], solver.t, U, L, b)
    decay = math.exp(b * solver.t)
    l1 = float(np.linalg.norm(st.v[f] - ue, axis=1).mean() / np.linalg.norm(ue, axis=1).mean())
    return dict(ke_ratio_error=out["kinetic_energy"] / info["ke0"] / decay**2 - 1.0,
                umax_error=out["max_speed"] / (U * decay) - 1.0,
                velocity_l1_error=l1, t_scaled=solver.t / info["time_scale"])


def decay_rate(t: np.ndarray, y: np.ndarray) -> float:
    """−d log y / dt by least squares over the finite, positive samples."""
    ok = np.isfinite(y) & (y > 0)
    if ok.sum() < 2:
        return math.nan
    return float(-np.polyfit(t[ok], np.log(y[ok]), 1)[0])


def summarize(times: np.ndarray, records: list[dict], case: Case) -> dict:
    t = np.asarray(times) / case.info["time_scale"]  # in L/U
    b = case.info["decay_b"] * case.info["time_scale"]  # in U/L
    ke = np.array([r["kinetic_energy"] for r in records])
    um = np.array([r["max_speed"] for r in records])
    out = dict(ke_decay_rate=decay_rate(t, ke), ke_decay_rate_exact=-2.0 * b,
               umax_decay_rate=decay_rate(t, um), umax_decay_rate_exact=-b)
    out["ke_decay_rate_error"] = abs(out["ke_decay_rate"] / out["ke_decay_rate_exact"] - 1.0)
    out["umax_decay_rate_error"] = abs(out["umax_decay_rate"] / out["umax_decay_rate_exact"] - 1.0)
    out["velocity_l1_error_max"] = float(np.nanmax([r["velocity_l1_error"] for r in records]))
    out.update(error=out["ke_decay_rate_error"], error_name="ke_decay_rate_error")
    return out


def size(model: Model, p: TaylorGreenParameters) -> dict:
    """The particles `build` will allocate: the periodic L x L box, no walls."""
    L = model.length_scale
    dx = estimated_spacing(p.n_particles, L * L, p.spacing)
    return size_estimate(dx, L, (L / dx) ** 2, None, model)
