"""The linear stability analysis against the solver: a periodic box of wcsph fluid at rest.

    python -m sphsweep.bench.periodic_box [--integrators verlet leapfrog] [--factors 0.5 0.8 1.25 2]
                                          [--out FILE.jsonl]

An n × n lattice (32 × 32 by default) in a periodic unit box, no gravity, no walls, no free
surface, velocities seeded with Gaussian noise of 10⁻⁶ c0 (c0 = 10 m/s), stepped 2,000 fixed steps
of factor × the predicted edge `dt_linear` (analysis/stability_theory.py) of the scheme; the
energy guard is off, since the seeded noise is the only energy and growing it is the point.
Prints, and appends to --out as JSON lines, the largest speed's growth over the run (inf, null in
the JSON: the run diverged) for each integrator, each δ-SPH form (the gradient form, wcsph's default, and Molteni &
Colagrossi's less the hydrostatic difference) and each factor, and at the integrator's own CFL
step (0.5 for verlet, PySPH's 0.125 for the kick-drift schemes). Below 1 the noise decays, far
above 1 the mode the analysis found grows (docs/stability.md, "The linear analysis with δ-SPH's
gradient form"; tests/unit/test_stability_theory.py holds 0.5 × and 2 × of the default's).
"""

import argparse
import json
import math
from pathlib import Path

import numba
import numpy as np

from ..analysis.stability_theory import model_step_limit
from ..core.models import get_model, params
from ..core.solver import Solver
from ..core.state import FLUID, Domain
from ..scenes.base import block, lattice

C0 = 10.0  # m/s
CFL_STEPS = {"verlet": 0.5, "leapfrog": 0.125, "symplectic_euler": 0.125}


def box_model(integrator: str, delta_gradient: bool = True):
    """wcsph on a fixed step with `integrator` and the δ-SPH form asked for, energy guard off."""
    return get_model("wcsph").with_(timestep="fixed", guard_energy=0.0, integrator=integrator,
                                    delta_gradient=delta_gradient, delta_hydrostatic=not delta_gradient)


def edge(model, n: int = 32) -> float:
    """The predicted edge dt_linear (s) of `model` in the box of n × n."""
    dx = 1.0 / n
    return model_step_limit(model, h=model.h_over_dx * dx, dx=dx, volume=dx * dx, c=C0, nu=0.0)


def growth(model, dt: float, n: int = 32, steps: int = 2000, seed: int = 1) -> float:
    """max |v| after `steps` steps of dt (s) over max |v| at the start; inf if the run diverged."""
    dx = 1.0 / n
    dom = Domain(0.0, 1.0, 0.0, 1.0, True, True)
    prm = params(model.with_(dt=dt), dx=dx, mu=0.0, domain=dom, expected_speed=1.0, c0=C0,
                 gravity=(0.0, 0.0))
    v = 1e-6 * C0 * np.random.default_rng(seed).standard_normal((n * n, 2))
    s = Solver(block(lattice(0, 1, 0, 1, dx), FLUID, model.rho0, model.rho0 * dx * dx, v=v), dom, prm)
    v0 = np.abs(s.state.v).max()
    s.advance_to(math.inf, max_steps=steps)
    return math.inf if s.finished else float(np.abs(s.state.v).max() / v0)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--integrators", nargs="+", default=["verlet", "leapfrog"], choices=sorted(CFL_STEPS))
    ap.add_argument("--factors", nargs="+", type=float, default=[0.5, 0.8, 1.25, 2.0])
    ap.add_argument("--n", type=int, default=32)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--out", type=Path)
    a = ap.parse_args(argv)
    numba.set_num_threads(1)
    for integrator in a.integrators:
        for gradient in (True, False):
            model = box_model(integrator, gradient)
            dt_lin = edge(model, a.n)
            h = model.h_over_dx / a.n
            own = CFL_STEPS[integrator] * h / C0 / dt_lin
            grown = {f: growth(model, f * dt_lin, a.n, a.steps) for f in [*a.factors, own]}
            form = "gradient form" if gradient else "Molteni & Colagrossi"
            print(f"{integrator:16s} {form:22s} edge CFL {dt_lin * C0 / h:.4f}; growth at "
                  + ", ".join(f"{f:.3g} x: {g:.3g}" for f, g in grown.items())
                  + f"  (the last: its CFL {CFL_STEPS[integrator]} step)", flush=True)
            if a.out:
                with a.out.open("a") as fh:
                    # growth null: the run diverged (strict JSON has no infinity).
                    fh.write(json.dumps(dict(integrator=integrator, delta_gradient=gradient, n=a.n,
                                             steps=a.steps, edge_cfl=dt_lin * C0 / h, own_factor=own,
                                             growth={str(f): g if math.isfinite(g) else None
                                                     for f, g in grown.items()})) + "\n")


if __name__ == "__main__":
    main()
