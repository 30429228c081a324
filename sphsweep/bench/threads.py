"""Thread scaling of the step's parts: each O(N) loop and the grid build timed on 1 and 2 threads.

    python -m sphsweep.bench.threads [--n 10000] [--threads 1 2] [--rounds 2] [--out FILE.jsonl]

The 10k wcsph dam (μ = 0.25 Pa·s) after 300 steps (the collapse begun, the arrays re-sorted by
cell), the same state for every measurement (the step's cost moves as the flow does). Prints, and
appends to --out as JSON lines, for each round and thread count: the best of 5 repeats of each
part's call in ms (the grid build and its four stages, the scan, a kick, the particle re-sort per
step at its default interval) and the best of 3 runs of 150 steps; and where the fluid sits in the
particle arrays (fluid particles per quarter), which sets how evenly numba's static halves share a
fluid-only loop. Why: issue 16 asks 2 threads ≥ 1.8 × 1 thread; the pair passes
scale 1.97 ×, and what holds the step back is the rest (docs/speed.md "Levers measured and not
kept"). Compare ratios within one run: the machine is shared and noisy.
"""

import argparse
import json
import time
from pathlib import Path

import numba

from ..core import integrators, neighbours, solver
from ..core.state import FLUID
from .speed import build


def best_ms(f, reps: int = 200, repeats: int = 5) -> float:
    """The best over `repeats` of the mean time of `reps` calls of f (ms), after one call."""
    f()
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        for _ in range(reps):
            f()
        best = min(best, (time.perf_counter() - t) / reps)
    return best * 1e3


def start(n: int):
    """The dam at n fluid particles after 300 steps; the same state every call (the run is
    deterministic), so that every thread count times the same flow."""
    case, s = build("wcsph", n, 0.25)
    s.advance_to(float("inf"), max_steps=300)
    return s


def measure(n: int, threads: int) -> dict:
    """The parts of the step on `threads` threads (ms), from `start(n)`'s state."""
    numba.set_num_threads(threads)
    s = start(n)
    pa, g, prm = s.state.arrays(), s.grid, s.prm

    def grid():
        return neighbours.build_wet_grid(pa.x, pa.active, pa.kind, g.spec, g.cell_start, g.order, g.cell_of)

    r = dict(grid=best_ms(grid),
             assign=best_ms(lambda: neighbours._assign_cells(pa.x, pa.active, g.spec, g.cell_of)),
             fluid_ranges=best_ms(lambda: neighbours._fluid_cell_ranges(g.cell_of, pa.kind, g.spec, g.cell_start)))
    wet = g.cell_of.copy()
    copy = best_ms(lambda: g.cell_of.__setitem__(slice(None), wet))

    def drop():
        g.cell_of[:] = wet
        neighbours._drop_dry(pa.kind, g.spec, g.cell_start, g.cell_of)

    r["drop_dry"] = best_ms(drop) - copy
    grid()
    sorted_cells = g.cell_of.copy()
    r["counting_sort"] = best_ms(lambda: neighbours._counting_sort(sorted_cells, g.spec, g.cell_start, g.order))
    grid()
    r["scan"] = best_ms(lambda: solver.scan(pa, prm, s.e0))
    r["kick"] = best_ms(lambda: integrators._kick_arrays(pa.v, pa.a, pa.rho, pa.drho, pa.kind, pa.active,
                                                         0.0, False))
    every = max(prm.reorder_every, 1)
    r["reorder_per_step"] = best_ms(lambda: solver.reorder(pa, g.order, g.n_grid), reps=20) / every
    best = float("inf")
    for _ in range(3):
        s = start(n)  # the reorder above permuted the arrays: the step starts from the same state
        w0, n0 = s.wall_s, s.step_count
        s.advance_to(float("inf"), max_steps=150)
        best = min(best, (s.wall_s - w0) / (s.step_count - n0) * 1e3)
    r["step"] = best
    return r


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10_000)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    for key in ("n", "rounds"):
        if not getattr(args, key) >= 1:
            raise SystemExit(f"sphsweep.bench.threads: error: --{key}: must be ≥ 1, got {getattr(args, key)}")
    if not all(1 <= t <= numba.config.NUMBA_NUM_THREADS for t in args.threads):
        raise SystemExit(f"sphsweep.bench.threads: error: --threads {args.threads}: allowed 1 to "
                         f"{numba.config.NUMBA_NUM_THREADS} (NUMBA_NUM_THREADS)")
    s = start(args.n)
    fluid = (s.state.kind == FLUID) & s.state.active
    n = fluid.size
    quarters = [int(fluid[q * n // 4:(q + 1) * n // 4].sum()) for q in range(4)]
    lines = []
    for rnd in range(args.rounds):
        for t in args.threads:
            line = dict(bench="threads", round=rnd, threads=t, n_fluid=int(fluid.sum()), n_particles=n,
                        fluid_per_quarter=quarters, ms=measure(args.n, t))
            lines.append(line)
            print(json.dumps(line), flush=True)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        with open(args.out, "a") as f:
            for line in lines:
                f.write(json.dumps(line) + "\n")


if __name__ == "__main__":
    main()
