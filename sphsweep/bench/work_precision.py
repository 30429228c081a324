"""`python -m sphsweep.bench.work_precision` (`make bench`): run time against error.

Runs, into --out (default outputs/bench):

1. the Hydra sweep `python -m sphsweep +experiment=work_precision` (conf/experiment/
   work_precision.yaml: the validation scenes martin_moyce, taylor_green, hydrostatic × 100, 400
   and 1,600 fluid particles (`--full`: 6,400 too) × the solver variants of conf/solver/: kernel,
   pressure form, integrator, h/dx, time-step safety factor, shifting, corrected operators, and
   the `paper` model) into OUT/sweep;
2. a scaling run: the wcsph dam break from 500 to 200,000 fluid particles, each in a fresh process,
   giving the stepping cost per particle-step and the peak memory per particle;
3. the naive O(N²) numpy loop of the report (bench/naive.py) at the sizes where it finishes,
   so that every speed figure is also a ratio against it;

then collects everything into OUT/work_precision.nc, draws OUT/work_precision.png (error against
stepping wall time, log-log, per scene, a line per variant, the Pareto front marked) and
OUT/scaling.png, and writes OUT/work_precision.md (docs/work-precision.md's tables); the summaries are
analysis/work_precision.py's, the figures analysis/plots.py's. `--collect DIR` redoes the
collection for a sweep folder already run; `--quick` runs a tiny ladder (the smoke test).

Wall times are the solver's stepping time (compile or cache load apart, `compile_s`), of cases
run two at a time on the joblib launcher, one thread each.
"""

import argparse
import json
import math
import resource
import subprocess
import sys
import time
from pathlib import Path

from ..analysis.work_precision import collect_cases, table, to_dataset

LEVELS = (100, 400, 1600, 6400)
# --full: the fourth level (conf/experiment/work_precision.yaml runs the first three).
FULL = ["scenario.n_particles=" + ",".join(str(n) for n in LEVELS)]
SCALING = (500, 2000, 8000, 32000, 128000, 200000)
NAIVE = (500, 1000, 2000, 5000)
QUICK = ["+scenario=taylor_green", "scenario.n_particles=100,400", "+solver=wcsph,paper",
         "scenario.duration=0.05"]


def run_sweep(out: Path, extra=()) -> Path:
    sweep = out / "sweep"
    cmd = [sys.executable, "-m", "sphsweep", "+experiment=work_precision",
           f"hydra.sweep.dir={sweep}", *extra]
    print("+", " ".join(cmd[1:]), flush=True)
    subprocess.run(cmd, check=False)  # a diverged case is a result, not a failure of the benchmark
    return sweep


def scaling_case(n: int, steps: int) -> dict:
    """One size of the scaling run, in this process: stepping cost and peak memory (RSS) growth."""
    from ..core.models import get_model
    from ..core.solver import Solver
    from ..scenes import get_scene

    import numba

    numba.set_num_threads(1)
    warm = get_scene("dam").build(get_model("wcsph"), 0.25, n_particles=200)
    Solver(warm.particles, warm.domain, warm.params, warm.emitters).advance_to(math.inf, max_steps=2)
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    case = get_scene("dam").build(get_model("wcsph"), 0.25, n_particles=n)
    s = Solver(case.particles, case.domain, case.params, case.emitters)
    s.advance_to(math.inf, max_steps=5)  # the flow under way, the arrays reordered once
    w0, p0 = s.wall_s, s.particle_steps
    s.advance_to(math.inf, max_steps=steps)
    wall = s.wall_s - w0
    rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    n_total = int(case.particles.n)
    return dict(n_fluid=int(case.info["n_fluid"]), n_total=n_total, steps=steps, wall_s=wall,
                particle_steps_per_s=(s.particle_steps - p0) / wall,
                ns_per_particle_step=1e9 * wall / (s.particle_steps - p0),
                peak_rss_growth_bytes=rss1 - rss0, bytes_per_particle=(rss1 - rss0) / n_total,
                mean_neighbours=float(s.state.nnb[s.state.fluid].mean()))


def naive_case(n: int, steps: int = 2) -> dict:
    from ..core.models import get_model
    from ..scenes import get_scene
    from .naive import naive_paper_step

    case = get_scene("dam").build(get_model("paper"), 0.25, n_particles=n)
    fl = case.particles.kind == 0
    x, v, m = case.particles.x[fl].copy(), case.particles.v[fl].copy(), case.particles.mass[fl].copy()
    t0 = time.perf_counter()
    for _ in range(steps):
        naive_paper_step(x, v, m, case.params, case.params.dt)
    wall = time.perf_counter() - t0
    return dict(n_fluid=int(fl.sum()), steps=steps, wall_s=wall, particle_steps_per_s=fl.sum() * steps / wall)


def run_scaling(sizes, steps: int) -> list[dict]:
    rows = []
    for n in sizes:
        r = subprocess.run([sys.executable, "-m", "sphsweep.bench.work_precision", "--scaling-case",
                            str(n), "--steps", str(steps)], capture_output=True, text=True)
        if r.returncode != 0:
            print(f"scaling n={n}: failed: {r.stderr[-500:]}", file=sys.stderr)
            continue
        rows.append(json.loads(r.stdout.strip().splitlines()[-1]))
        print(json.dumps(rows[-1]), flush=True)
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("outputs/bench"))
    ap.add_argument("--quick", action="store_true", help="a tiny ladder (taylor_green, 2 sizes, 2 solvers)")
    ap.add_argument("--full", action="store_true",
                    help="the full grid: 6,400 particles too (about 8 x the default grid's run time)")
    ap.add_argument("--collect", type=Path, default=None, help="collect an existing sweep folder only")
    ap.add_argument("--skip-scaling", action="store_true")
    ap.add_argument("--steps", type=int, default=20, help="steps per size of the scaling run")
    ap.add_argument("--scaling-case", type=int, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.scaling_case is not None:
        print(json.dumps(scaling_case(args.scaling_case, args.steps)))
        return 0
    args.out.mkdir(parents=True, exist_ok=True)
    if args.quick and args.full:
        print("sphsweep.bench.work_precision: error: --quick and --full: pick one", file=sys.stderr)
        return 2
    sweep = args.collect or run_sweep(args.out, QUICK if args.quick else FULL if args.full else ())
    scaling, naive = [], []
    if not args.skip_scaling:
        scaling = run_scaling((500, 2000) if args.quick else SCALING, args.steps)
        naive = [naive_case(n) for n in ((500,) if args.quick else NAIVE)]
        for r in naive:
            print(json.dumps({"naive": r}), flush=True)
    rows = collect_cases(sweep)
    if not rows:
        print(f"sphsweep.bench.work_precision: error: no cases under {sweep}", file=sys.stderr)
        return 1
    from ..analysis import plots
    from ..io.dataset import write_atomic

    ds = to_dataset(rows, scaling, naive, " ".join(["python -m sphsweep.bench.work_precision", *(argv or sys.argv[1:])]))
    write_atomic(ds, args.out / "work_precision.nc")
    figs = [plots.work_precision_figure(ds, args.out / "work_precision.png"),
            plots.scaling_figure(ds, args.out / "scaling.png")]
    md = table(ds, rows)
    (args.out / "work_precision.md").write_text(md + "\n")
    print(md)
    print(f"\nwork-precision: {args.out / 'work_precision.nc'}, {args.out / 'work_precision.md'}, "
          + ", ".join(str(f) for f in figs if f))
    return 0


if __name__ == "__main__":
    sys.exit(main())
