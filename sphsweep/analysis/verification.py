"""Each SPH operator against a manufactured field, as the compiled pair pass computes it: the
observed order of the pressure gradient, the viscous Laplacian and the velocity divergence, with
the standard and the corrected operators (core/terms/correction.py), on a lattice and on a
jittered one (Negi & Ramachandran 2022's operator tests; the whole scheme is scenes/mms.py).

On the periodic box [0, L]² with k = 2π/L, n × n particles at spacing dx = L/n, ρ = ρ0, V = dx²:

    gradient:    p = P sin kx sin ky, v = 0, μ = 0        a = −∇p/ρ0
    Laplacian:   u = U (sin kx cos ky, −cos kx sin ky), p = 0      a = ν ∇²u = −2 k² ν u
    divergence:  v = U (sin kx, sin ky), p = 0              dρ/dt = −ρ0 ∇·v = −ρ0 U k (cos kx + cos ky)

The error is the L1 norm over the particles of |SPH − exact| over the mean |exact|. `jitter` moves
each particle by a uniform random fraction of dx in each axis (seeded, so a level is reproducible);
the lattice itself makes the standard operators' error a constant factor (0.966 of the exact
gradient and Laplacian at h = 2.5 dx) that no resolution removes.
"""

import math

import numpy as np
import xarray as xr

from ..core.models import Model, get_model, params
from ..core.neighbours import Grid, build_grid, make_grid
from ..core.passes import PairSwitches, pair_pass
from ..core.state import FLUID, Domain, Particles
from ..scenes.base import lattice
from .accuracy import orders

OPERATORS = ("gradient", "laplacian", "divergence")
LEVELS = (20, 40, 80, 160)


def _state(n: int, jitter: float, seed: int, L: float, rho0: float) -> Particles:
    dx = L / n
    g = lattice(0.0, L, 0.0, L, dx)
    x = g + np.random.default_rng(seed).uniform(-jitter, jitter, g.shape) * dx
    m = n * n
    return Particles(x=x % L, v=np.zeros((m, 2)), rho=np.full(m, rho0), p=np.zeros(m),
                     mass=np.full(m, rho0 * dx * dx), kind=np.full(m, FLUID, np.int8),
                     active=np.ones(m, bool))


def operator_error(operator: str, n: int, model: Model, jitter: float = 0.0, seed: int = 0) -> float:
    """The L1 relative error of one operator of `model` (its kernel, h/dx and operators) at n × n."""
    L, rho0 = model.length_scale, model.rho0
    U = 1.0
    P = rho0 * U * U
    nu = 0.01
    k = 2 * math.pi / L
    st = _state(n, jitter, seed, L, rho0)
    box = Domain(0.0, L, 0.0, L, periodic_x=True, periodic_y=True)
    mu = rho0 * nu if operator == "laplacian" else 0.0
    prm = params(model.with_(clamp_pressure=False), dx=L / n, mu=mu, domain=box, expected_speed=U)
    x, y = st.x[:, 0], st.x[:, 1]
    corrected = model.operators == "corrected"
    if operator == "gradient":
        st.p[:] = P * np.sin(k * x) * np.sin(k * y)
        exact = -P * k * np.stack([np.cos(k * x) * np.sin(k * y), np.sin(k * x) * np.cos(k * y)], 1) / rho0
    elif operator == "laplacian":
        st.v[:] = U * np.stack([np.sin(k * x) * np.cos(k * y), -np.cos(k * x) * np.sin(k * y)], 1)
        exact = -2 * k * k * nu * st.v
    else:
        st.v[:] = U * np.stack([np.sin(k * x), np.sin(k * y)], 1)
        exact = -rho0 * U * k * (np.cos(k * x) + np.cos(k * y))
    wendland = model.kernel == "wendland2d"
    sw = PairSwitches(accelerations=True, momentum=model.pressure == "momentum",
                      viscosity=2 if operator == "laplacian" else 0, av=False, rep=False,
                      continuity=operator == "divergence", diffusion=False, periodic=True,
                      wendland=wendland, shifting=False, corrected=corrected)
    grid = Grid(make_grid(box, prm.h, 3 * prm.h), st.n)
    pa = st.arrays()
    n_grid = build_grid(pa.x, pa.active, grid.spec, grid.cell_start, grid.order, grid.cell_of)
    pair_pass(sw)(pa, grid.spec, grid.cell_start, grid.order, grid.cell_of, n_grid, prm, 0.0, 0.0, 0.0)
    got = st.drho if operator == "divergence" else st.a
    err = np.abs(got - exact).reshape(st.n, -1).sum(1).mean() / np.abs(exact).reshape(st.n, -1).sum(1).mean()
    return float(err)


def operator_orders(levels=LEVELS, jitters=(0.0, 0.1), variants=("standard", "corrected"),
                    model: Model | None = None) -> xr.Dataset:
    """Errors and observed orders over (operator, operators variant, jitter, level)."""
    base = model or get_model("wcsph")
    shape = (len(OPERATORS), len(variants), len(jitters), len(levels))
    err = np.full(shape, np.nan)
    for a, op in enumerate(OPERATORS):
        for b, var in enumerate(variants):
            for c, jit_ in enumerate(jitters):
                for d, n in enumerate(levels):
                    err[a, b, c, d] = operator_error(op, n, base.with_(operators=var), jit_, seed=d)
    dx = base.length_scale / np.asarray(levels, float)
    order = np.full(shape[:3], np.nan)
    pair = np.full(shape, np.nan)
    for idx in np.ndindex(*shape[:3]):
        order[idx], pair[idx] = orders(dx, err[idx])
    dims = ("operator", "operators", "jitter", "op_level")
    return xr.Dataset(
        {"operator_error": (dims, err, {"long_name": "L1 error of the operator over the mean exact value",
                                        "units": "1"}),
         "operator_order": (dims[:3], order, {"long_name": "observed order, least squares over the levels",
                                              "units": "1"}),
         "operator_order_pairwise": (dims, pair, {"long_name": "observed order between this level and the "
                                                               "previous", "units": "1"})},
        coords={"operator": list(OPERATORS), "operators": list(variants),
                "jitter": ("jitter", np.asarray(jitters, float), {"long_name": "particle jitter",
                                                                   "units": "1", "comment": "a fraction of dx"}),
                "op_level": ("op_level", np.asarray(levels), {"long_name": "particles across the box",
                                                              "units": "1"})},
        attrs={"model": base.name, "h_over_dx": base.h_over_dx, "kernel": base.kernel})


def operator_table(ds: xr.Dataset) -> str:
    """The markdown table of the operator errors and orders."""
    levels = [int(n) for n in ds["op_level"].values]
    head = " | ".join(f"{n}²" for n in levels)
    lines = [f"| operator | operators | jitter | {head} | order |",
             "|---|---|---:|" + "---:|" * len(levels) + "---:|"]
    for op in ds["operator"].values:
        for var in ds["operators"].values:
            for j in ds["jitter"].values:
                e = ds["operator_error"].sel(operator=op, operators=var, jitter=j).values
                o = float(ds["operator_order"].sel(operator=op, operators=var, jitter=j))
                lines.append(f"| {op} | {var} | {j:g} dx | " + " | ".join(f"{v:.3g}" for v in e)
                             + f" | {o:.2f} |")
    return "\n".join(lines)
