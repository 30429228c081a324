"""Manufactured solution: a steady flow made exact by a source term, the whole scheme's verification.

About 5 s on 2 cores at the default 1,600 particles (wcsph; 40 × 40, to t = 1 L/U).

The flows and their source are in core/terms/forcing.py: `walls=false` is the periodic box of
counter-rotating cells, u = U sin kx cos ky, v = −U cos kx sin ky, p = P sin kx sin ky (k = 2π/L);
`walls=true` the channel periodic in x between no-slip plates at y = 0 and L (Adami wall
particles), u = (U/2) sin kx sin 2b, v = −U cos kx sin² b, p = P sin kx sin² b (b = πy/L). U =
`speed` √(gL), P = `pressure` ρ0 U², ν = U L / Re. No gravity; the pressure clamp is off (p < 0 in
half the box) and so is the energy guard (the source does work all along).

The particles start on a lattice with the exact velocity, the exact pressure's density and mass
ρ dx²; every error comes from the scheme. Error measures (diagnostics.nc), at each output over the
fluid particles: `velocity_l1_error` (mean |u − u_exact| over the mean |u_exact|),
`pressure_l1_error` (mean |p − p_exact − offset| / P) and `pressure_offset` (the mean of p − p_exact,
over P: the drift of the continuity density's mean, see `errors`). Summary attributes: their values at the end and the
largest over the run; `error` is the end's velocity error, whose slope against the spacing over a
ladder is the scheme's observed order (bench/accuracy.py).
"""

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..checks import positive
from ..core.eos import density_np
from ..core.models import Model, params
from ..core.state import FLUID, WALL, Domain, Particles
from ..core.terms.forcing import FORCINGS, exact_np
from .base import (Case, block, estimated_spacing, lattice, plate_wall_positions, size_estimate,
                   spacing_for)


@dataclass(frozen=True)
class MmsParameters:
    """Every parameter of mms with its default (`scenario.<field>` on the command line). Speeds in
    √(gL), pressures in ρ0 U², times in L/U."""

    n_particles: int = 1600  # fluid particles (40 × 40); sets the spacing unless `spacing` is given
    spacing: Optional[float] = None  # particle spacing (model length unit); overrides n_particles
    walls: bool = False  # false: the periodic cells; true: the channel between no-slip plates
    reynolds: float = 50.0  # U L / ν: sets μ when `viscosity` is not given
    speed: float = 0.1  # U / √(gL)
    pressure: float = 1.0  # P / (ρ0 U²)
    duration: float = 1.0  # / (L/U)
    output_every: float = 0.05  # / (L/U)

    def check(self) -> None:
        """Refuse a Reynolds number, speed or pressure scale ≤ 0."""
        positive("scenario.reynolds", self.reynolds)
        positive("scenario.speed", self.speed)
        positive("scenario.pressure", self.pressure)


def default_viscosity(model: Model, p: MmsParameters) -> float:
    """μ = ρ0 U L / Re (model units)."""
    L = model.length_scale
    return model.rho0 * p.speed * math.sqrt(model.gravity * L) * L / p.reynolds


def build(model: Model, mu: float, p: MmsParameters) -> Case:
    """The manufactured-solution case for `model` at dynamic viscosity mu."""
    L = model.length_scale
    U = p.speed * math.sqrt(model.gravity * L)
    P = p.pressure * model.rho0 * U * U
    code = FORCINGS["channel" if p.walls else "cells"]
    dx = spacing_for(p.n_particles, L * L, p.spacing, fit=L)
    x = lattice(0.0, L, 0.0, L, dx)
    domain = Domain(0.0, L, 0.0, L, periodic_x=True, periodic_y=not p.walls)
    closed = model.with_(clamp_pressure=False, guard_energy=0.0)
    prm = params(closed, dx=dx, mu=mu, domain=domain, expected_speed=U, gravity=(0.0, 0.0),
                 forcing=(code, U, P, L))
    vel, p0 = exact_np(x, code, U, P, L)
    rho = density_np(p0, prm)
    fluid = block(x, FLUID, rho, 0.0, v=vel)
    fluid.mass[:] = rho * dx * dx
    blocks = [fluid]
    walls = [((0.0, 0.0), (L, 0.0)), ((0.0, L), (L, L))]
    if p.walls and model.boundary == "wall_particles":
        layers = int(math.ceil(prm.h / dx))
        for y, below in ((0.0, True), (L, False)):
            blocks.append(block(plate_wall_positions(0.0, L, y, dx, layers, below), WALL, model.rho0,
                                model.rho0 * dx * dx))
    parts = Particles.concatenate(*blocks)
    t_unit = L / U
    info = dict(L=L, g=0.0, dx=dx, h=prm.h, c0=prm.c0, rho0=model.rho0, mu=mu, mass=float(fluid.mass.mean()),
                expected_speed=U, speed=U, pressure_scale=P, forcing=code,
                reynolds=U * L * model.rho0 / mu if mu > 0 else math.inf, time_scale=t_unit,
                n_fluid=int(x.shape[0]), n_wall=int((parts.kind == WALL).sum()),
                scene_changes="clamp_pressure=False, guard_energy=0 (closed, driven flow)")
    case = Case("mms", parts, domain, prm, np.zeros((0, 10)), p.duration * t_unit,
                p.output_every * t_unit, info, (), walls if p.walls else [
                    ((0, 0), (L, 0)), ((L, 0), (L, L)), ((L, L), (0, L)), ((0, L), (0, 0))])
    case.measure = measure
    case.summarize = summarize
    return case


def errors(st, info: dict) -> tuple[float, float, float]:
    """(velocity L1 error, pressure L1 error about the mean, mean pressure offset) of the fluid
    against the manufactured solution (the pressure ones over P).

    The offset is apart because a weakly compressible closed box keeps no pressure level of its
    own: the continuity density's mean drifts (Σ_i V_i dρ_i/ρ_i is not conserved by the SPH
    divergence on moving particles), which moves every pressure alike and no pressure gradient.
    """
    f = st.fluid
    P = info["pressure_scale"]
    vel, pres = exact_np(st.x[f], info["forcing"], info["speed"], P, info["L"])
    ev = float(np.linalg.norm(st.v[f] - vel, axis=1).mean() / np.linalg.norm(vel, axis=1).mean())
    offset = float((st.p[f] - pres).mean())
    ep = float(np.abs(st.p[f] - pres - offset).mean() / P)
    return ev, ep, offset / P


def measure(solver, case: Case, out: dict) -> dict:
    ev, ep, off = errors(solver.state, case.info)
    return dict(velocity_l1_error=ev, pressure_l1_error=ep, pressure_offset=off,
                t_scaled=solver.t / case.info["time_scale"])


def summarize(times: np.ndarray, records: list[dict], case: Case) -> dict:
    ev = np.array([r["velocity_l1_error"] for r in records])
    ep = np.array([r["pressure_l1_error"] for r in records])
    out = dict(velocity_l1_error_end=float(ev[-1]) if ev.size else math.nan,
               velocity_l1_error_max=float(np.nanmax(ev)) if ev.size else math.nan,
               pressure_l1_error_end=float(ep[-1]) if ep.size else math.nan,
               pressure_l1_error_max=float(np.nanmax(ep)) if ep.size else math.nan)
    out.update(error=out["velocity_l1_error_end"], error_name="velocity_l1_error_end")
    return out


def size(model: Model, p: MmsParameters) -> dict:
    """The particles `build` will allocate: the L x L box, and the channel's plates of wall rows."""
    L = model.length_scale
    dx = estimated_spacing(p.n_particles, L * L, p.spacing)
    n_wall = 2 * math.ceil(model.h_over_dx) * L / dx if (p.walls and model.boundary == "wall_particles") else 0.0
    return dict(size_estimate(dx, L, (L / dx) ** 2, None, model), n_wall=n_wall)
