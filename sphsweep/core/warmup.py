"""`python -m sphsweep.core.warmup SWITCHES_JSON`: compile one variant of the core into the numba
cache and exit.

Run by `jit.ensure_cached` in a child process when the cache folder does not hold the variant yet,
so that every run (the first of a fresh checkout included) loads the cached machine code instead of
running the copy compiled in-process (jit.py says why they can differ). A block of 36 fluid
particles on a floor of wall particles, stepped a few times with the variant's compiled code: every
compiled function a run calls from Python is called here with the same argument types (the
switches select code, not types, so a variant runs on any state).
"""

import json
import sys

import numpy as np

from .emitters import N_COLUMNS
from .models import get_model, params
from .passes import PairSwitches
from .rhs import Switches
from .solver import Solver
from .state import FLUID, WALL, Domain, Particles


def switches_from_json(text: str) -> Switches:
    """The `Switches` that json.dumps wrote as nested lists."""
    integrator, summation, walls, split, forces, rate, *rest = json.loads(text)
    return Switches(integrator, summation, walls, split, PairSwitches(*forces), PairSwitches(*rate),
                    *rest)


def warm(sw: Switches) -> None:
    dx = 0.05
    model = get_model("wcsph")
    fx, fy = np.meshgrid((np.arange(6) + 0.5) * dx, (np.arange(6) + 0.5) * dx)
    wx, wy = np.meshgrid((np.arange(-3, 23) + 0.5) * dx, -(np.arange(3) + 0.5) * dx)
    x = np.concatenate([np.stack([fx.ravel(), fy.ravel()], 1), np.stack([wx.ravel(), wy.ravel()], 1)])
    n_fluid = fx.size
    kind = np.where(np.arange(x.shape[0]) < n_fluid, FLUID, WALL).astype(np.int8)
    domain = Domain(0.0, 1.0, 0.0, 1.0)
    prm = params(model, dx=dx, mu=0.25, domain=domain, expected_speed=1.0,
                 forcing=(sw.forcing, 1.0, 1.0, 1.0))
    n = x.shape[0]
    parts = Particles(x=x, v=np.zeros((n, 2)), rho=np.full(n, model.rho0),
                      mass=np.full(n, model.rho0 * dx * dx), kind=kind, active=np.ones(n, bool))
    solver = Solver(parts, domain, prm, np.zeros((0, N_COLUMNS)), switches_=sw)
    solver.run(20 * prm.dt, every=10 * prm.dt)


if __name__ == "__main__":
    warm(switches_from_json(sys.argv[1]))
