"""Speed benchmark: particle-steps per second of the wcsph dam break, and the naive O(N²) yardstick.

    python -m sphsweep.bench.speed [--repeats 5] [--integrators verlet leapfrog] [--out outputs/bench/speed.jsonl]
    python -m sphsweep.bench.speed --baseline REV [--rounds 3] [the options above]

Prints one JSON line per configuration (and appends it to --out): model, integrator, n_particles (fluid),
n_wall, threads, viscosity, steps, wall_s (best), wall_s_median, compile_s (this process's first
call: loading numba's cache or compiling), particle_steps_per_s (best and median; fluid particles
× steps / wall), mean_neighbours, and for the naive line the ratio of our speed to it, measured in
the same run. The machine is shared and noisy: compare ratios within one run.

--baseline REV times commit REV and the working tree in one run: REV is checked out into a
temporary git worktree, and the two trees' own `bench.speed` run in alternating processes (each
with its tree first on PYTHONPATH, its own numba cache), `--rounds` times. For each configuration
it prints the best particle-steps per second over all rounds and the median of the rounds' medians
for both trees, and their ratios (working tree / REV: above 1 is faster), as a table and as JSON
lines with "baseline": REV (appended to --out). REV's bench must take the same options (ebc35c3's
does). The naive yardstick is left out of such a run.
"""

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np
import yaml

from ..core.models import get_model
from ..core.solver import Solver
from ..scenes import get_scene
from .naive import naive_paper_step


def build(model: str, n: int, mu: float, integrator: str | None = None, overrides: dict | None = None):
    """The dam at n with `model`, its integrator and any other fields (overrides) replaced."""
    m = get_model(model)
    if integrator:
        m = m.with_(integrator=integrator)
    if overrides:
        m = m.with_(**overrides)
    case = get_scene("dam").build(m, mu, n_particles=n)
    return case, Solver(case.particles, case.domain, case.params, case.emitters)


def measure(model: str, n: int, mu: float, threads: int, steps: int, repeats: int,
            warmup: int = 300, integrator: str | None = None, overrides: dict | None = None) -> dict:
    """Best and median of `repeats` runs of `steps` steps from the same start (after a warm-up);
    integrator None keeps the model's; overrides: other model fields (--set)."""
    numba.set_num_threads(threads)
    t0 = time.perf_counter()
    case, s = build(model, n, mu, integrator, overrides)
    s.advance_to(float("inf"), max_steps=2)
    compile_s = time.perf_counter() - t0
    walls, rates, nnb = [], [], []
    for _ in range(repeats):
        case, s = build(model, n, mu, integrator, overrides)
        # Start from a moving state (the collapse begun), not the ordered lattice of t = 0.
        s.advance_to(float("inf"), max_steps=warmup)
        before, w0 = s.particle_steps, s.wall_s
        s.advance_to(float("inf"), max_steps=steps)
        wall = s.wall_s - w0
        walls.append(wall)
        rates.append((s.particle_steps - before) / wall)
        fl = s.state.fluid
        nnb.append(float(s.state.nnb[fl].mean()))
    return dict(model=model, integrator=integrator or get_model(model).integrator, scene="dam",
                overrides=dict(overrides or {}),
                n_particles=int(case.info["n_fluid"]),
                n_wall=int(case.info["n_wall"]), threads=threads, viscosity=mu, steps=steps,
                repeats=repeats, wall_s=min(walls), wall_s_median=statistics.median(walls),
                compile_s=compile_s, particle_steps_per_s=max(rates),
                particle_steps_per_s_median=statistics.median(rates),
                mean_neighbours=statistics.mean(nnb))


def measure_naive(n: int, steps: int, threads: int, repeats: int) -> dict:
    """The naive dense-numpy report loop at n particles, and our `paper` model on the same case."""
    case, _ = build("paper", n, 0.25)
    fl = case.particles.kind == 0
    walls = []
    for _ in range(repeats):
        x = case.particles.x[fl].copy()
        v = case.particles.v[fl].copy()
        m = case.particles.mass[fl].copy()
        t0 = time.perf_counter()
        for _ in range(steps):
            naive_paper_step(x, v, m, case.params, case.params.dt)
        walls.append(time.perf_counter() - t0)
    rate = n * steps / min(walls)
    ours = measure("paper", n, 0.25, threads, 200, repeats)
    return dict(model="paper-naive-numpy", scene="dam", n_particles=int(fl.sum()), threads=threads,
                viscosity=0.25, steps=steps, repeats=repeats, wall_s=min(walls),
                wall_s_median=statistics.median(walls), compile_s=0.0,
                particle_steps_per_s=rate, mean_neighbours=ours["mean_neighbours"],
                ours_particle_steps_per_s=ours["particle_steps_per_s"],
                speedup_vs_naive=ours["particle_steps_per_s"] / rate)


KEY = ("model", "integrator", "n_particles", "threads", "viscosity")


def _git(root: Path, *args: str) -> str:
    done = subprocess.run(["git", *args], cwd=root, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"sphsweep.bench.speed: error: git {' '.join(args)}: {done.stderr.strip()}")
    return done.stdout.strip()


def _run_tree(tree: Path, options: list[str]) -> list[dict]:
    """One `bench.speed` process of `tree` (its package first on the path); its JSON lines."""
    env = dict(os.environ, PYTHONPATH=str(tree) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    done = subprocess.run([sys.executable, "-m", "sphsweep.bench.speed", *options, "--naive-n", "0"],
                          cwd=tree, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        tail = "\n".join(done.stderr.strip().splitlines()[-5:])
        raise SystemExit(f"sphsweep.bench.speed: error: the benchmark of {tree} failed:\n{tail}")
    return [json.loads(line) for line in done.stdout.splitlines() if line.startswith("{")]


# Simulated time per wall second, with each tree's own default step: written against the API that
# ebc35c3 and later share (get_scene, get_model, Solver.advance_to), so any such REV runs it.
SIM_SNIPPET = """
import json, sys, time, numba
from sphsweep.core.models import get_model
from sphsweep.core.solver import Solver
from sphsweep.scenes import get_scene
n, threads, mu, t_warm, span, repeats = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5]), int(sys.argv[6])
numba.set_num_threads(threads)
best = None
for _ in range(repeats):
    case = get_scene("dam").build(get_model("wcsph"), mu, n_particles=n)
    s = Solver(case.particles, case.domain, case.params, case.emitters)
    s.advance_to(t_warm)
    w0, k0 = s.wall_s, s.step_count
    s.advance_to(t_warm + span)
    d = dict(n_particles=int(case.info["n_fluid"]), threads=threads, viscosity=mu, t_warm=t_warm,
             span_s=span, wall_s=s.wall_s - w0, steps=s.step_count - k0)
    if best is None or d["wall_s"] < best["wall_s"]:
        best = d
best["sim_s_per_wall_s"] = best["span_s"] / best["wall_s"]
print(json.dumps(best))
"""


def _sim_tree(tree: Path, n: int, threads: int, mu: float, t_warm: float, span: float,
              repeats: int) -> dict:
    """Simulated seconds per wall second of the dam at n in one process of `tree` (best of repeats)."""
    env = dict(os.environ, PYTHONPATH=str(tree) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    done = subprocess.run([sys.executable, "-c", SIM_SNIPPET, str(n), str(threads), str(mu),
                           str(t_warm), str(span), str(repeats)], cwd=tree, env=env,
                          capture_output=True, text=True)
    if done.returncode != 0:
        tail = "\n".join(done.stderr.strip().splitlines()[-5:])
        raise SystemExit(f"sphsweep.bench.speed: error: the simulated-time run of {tree} failed:\n{tail}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def compare(rev: str, rounds: int, options: list[str], out: Path | None, sim: tuple | None = None) -> list[dict]:
    """Time commit `rev` and the working tree in alternating processes; print and return the ratios.

    sim: (sizes, threads, t_warm, span, repeats) to also time simulated seconds per wall second of
    the dam (μ = 0.25) with each tree's own default step, or None."""
    root = Path(__file__).resolve().parents[2]
    sha = _git(root, "rev-parse", "--verify", f"{rev}^{{commit}}")
    head = _git(root, "describe", "--always", "--dirty")
    if not rounds >= 1:
        raise SystemExit(f"sphsweep.bench.speed: error: --rounds: must be ≥ 1, got {rounds}")
    work = Path(tempfile.mkdtemp(prefix="sphsweep-baseline-"))
    base = work / "tree"
    _git(root, "worktree", "add", "--detach", str(base), sha)
    runs = {"baseline": [], "working": []}
    sims = {"baseline": {}, "working": {}}
    try:
        for r in range(rounds):
            for name, tree in (("baseline", base), ("working", root)):
                if options:
                    runs[name].append({tuple(d[k] for k in KEY): d for d in _run_tree(tree, options)})
                if sim:
                    sizes, threads, t_warm, span, repeats = sim
                    for n in sizes:
                        d = _sim_tree(tree, n, threads, 0.25, t_warm, span, repeats)
                        sims[name].setdefault(n, []).append(d)
                print(f"round {r + 1}/{rounds}: {name} done", file=sys.stderr, flush=True)
    finally:
        _git(root, "worktree", "remove", "--force", str(base))
        shutil.rmtree(work, ignore_errors=True)
    lines = []
    for key in (runs["working"][0] if runs["working"] else ()):
        if not all(key in run for run in runs["baseline"] + runs["working"]):
            continue
        stats = {}
        for name, per_round in runs.items():
            stats[name] = (max(run[key]["particle_steps_per_s"] for run in per_round),
                           statistics.median(run[key]["particle_steps_per_s_median"] for run in per_round))
        lines.append(dict(zip(KEY, key), baseline=rev, baseline_commit=sha[:12], working=head,
                          rounds=rounds, baseline_best=stats["baseline"][0],
                          working_best=stats["working"][0], baseline_median=stats["baseline"][1],
                          working_median=stats["working"][1],
                          ratio_best=stats["working"][0] / stats["baseline"][0],
                          ratio_median=stats["working"][1] / stats["baseline"][1]))
    for n in sims["working"]:
        best = {name: max(sims[name][n], key=lambda d: d["sim_s_per_wall_s"]) for name in sims}
        med = {name: statistics.median(d["sim_s_per_wall_s"] for d in sims[name][n]) for name in sims}
        lines.append(dict(measure="sim_s_per_wall_s", n_particles=best["working"]["n_particles"],
                          threads=best["working"]["threads"], viscosity=0.25, baseline=rev,
                          baseline_commit=sha[:12], working=head, rounds=rounds,
                          t_warm=best["working"]["t_warm"], span_s=best["working"]["span_s"],
                          baseline_steps=best["baseline"]["steps"], working_steps=best["working"]["steps"],
                          baseline_best=best["baseline"]["sim_s_per_wall_s"],
                          working_best=best["working"]["sim_s_per_wall_s"],
                          baseline_median=med["baseline"], working_median=med["working"],
                          ratio_best=best["working"]["sim_s_per_wall_s"] / best["baseline"]["sim_s_per_wall_s"],
                          ratio_median=med["working"] / med["baseline"]))
    print(f"fluid particle-steps per second, working tree {head} against {rev} ({sha[:12]}), "
          f"{rounds} alternating rounds; best of all repeats, median of the rounds' medians")
    print(f"{'model':6s} {'integrator':16s} {'n':>6s} {'thr':>3s} {'mu':>5s} "
          f"{'REV best':>9s} {'now best':>9s} {'ratio':>6s} {'REV med':>9s} {'now med':>9s} {'ratio':>6s}")
    for d in lines:
        if d.get("measure") == "sim_s_per_wall_s":
            print(f"simulated s per wall s, dam {d['n_particles']} fluid, {d['threads']} thr, "
                  f"{d['span_s']:g} s from {d['t_warm']:g} s: REV best {d['baseline_best']:.4f} "
                  f"({d['baseline_steps']} steps), now {d['working_best']:.4f} ({d['working_steps']} "
                  f"steps), ratio {d['ratio_best']:.3f}; medians {d['baseline_median']:.4f} / "
                  f"{d['working_median']:.4f}, ratio {d['ratio_median']:.3f}")
            continue
        print(f"{d['model']:6s} {d['integrator']:16s} {d['n_particles']:6d} {d['threads']:3d} "
              f"{d['viscosity']:5.2f} {d['baseline_best'] / 1e6:8.2f}M {d['working_best'] / 1e6:8.2f}M "
              f"{d['ratio_best']:6.3f} {d['baseline_median'] / 1e6:8.2f}M "
              f"{d['working_median'] / 1e6:8.2f}M {d['ratio_median']:6.3f}")
    for d in lines:
        print(json.dumps(d), flush=True)
    if out:
        out.parent.mkdir(parents=True, exist_ok=True)
        with open(out, "a") as f:
            for d in lines:
                f.write(json.dumps({**d, "date": time.strftime("%Y-%m-%dT%H:%M:%S")}) + "\n")
    return lines


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--sizes", type=int, nargs="+", default=[500, 10_000])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--integrators", nargs="+", default=["verlet", "leapfrog"],
                    help="wcsph integrators to time, in the same run (default: verlet leapfrog)")
    ap.add_argument("--naive-n", type=int, default=5000)
    ap.add_argument("--naive-steps", type=int, default=2)
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--baseline", metavar="REV", default=None,
                    help="also time commit REV (a temporary git worktree) in the same run and print "
                         "the ratios working tree / REV")
    ap.add_argument("--rounds", type=int, default=3,
                    help="with --baseline: alternations of the two trees (default 3)")
    ap.add_argument("--sim-span", type=float, default=0.0, metavar="S",
                    help="with --baseline: also time S simulated seconds of the dam (μ = 0.25, "
                         "after --sim-warm) at each size with each tree's own default step, "
                         "simulated seconds per wall second (the step included)")
    ap.add_argument("--sim-warm", type=float, default=0.05, metavar="S")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a wcsph model field for every configuration, e.g. --set operators=corrected "
                         "(repeatable; with --baseline, REV's bench must know --set too)")
    ap.add_argument("--sim-only", action="store_true",
                    help="with --baseline and --sim-span: the simulated-time runs alone")
    args = ap.parse_args(argv)
    for key in ("repeats", "rounds", "steps"):
        if not getattr(args, key) >= 1:
            raise SystemExit(f"sphsweep.bench.speed: error: --{key}: must be ≥ 1, got {getattr(args, key)}")
    if not (args.sim_span >= 0 and args.sim_warm >= 0):
        raise SystemExit(f"sphsweep.bench.speed: error: --sim-span and --sim-warm: must be ≥ 0, got "
                         f"{args.sim_span}, {args.sim_warm}")
    overrides = {}
    for item in args.set:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise SystemExit(f"sphsweep.bench.speed: error: --set={item!r} is not allowed; allowed: "
                             "KEY=VALUE with KEY a model field, e.g. operators=corrected")
        overrides[key] = yaml.safe_load(value)
    if overrides:
        try:
            get_model("wcsph").with_(**overrides)
        except (ValueError, TypeError) as e:
            raise SystemExit(f"sphsweep.bench.speed: error: --set: {e}")
    if args.baseline:
        options = ["--repeats", str(args.repeats), "--steps", str(args.steps),
                   "--sizes", *map(str, args.sizes), "--threads", *map(str, args.threads),
                   "--integrators", *args.integrators, *(f"--set={o}" for o in args.set)]
        sim = ((tuple(args.sizes), max(args.threads), args.sim_warm, args.sim_span, args.repeats)
               if args.sim_span > 0 else None)
        if args.sim_only and not sim:
            raise SystemExit("sphsweep.bench.speed: error: --sim-only: needs --sim-span > 0")
        compare(args.baseline, args.rounds, [] if args.sim_only else options, args.out, sim)
        return
    host = dict(machine=platform.machine(), cpus=os.cpu_count(), numba=numba.__version__,
                numpy=np.__version__, threading_layer=None)
    lines = []
    for n in args.sizes:
        for threads in args.threads:
            for mu in (0.25, 0.0) if n == max(args.sizes) else (0.25,):
                for integrator in args.integrators:
                    lines.append(measure("wcsph", n, mu, threads, args.steps, args.repeats,
                                         integrator=integrator, overrides=overrides))
                    host["threading_layer"] = numba.threading_layer()
                    print(json.dumps({**lines[-1], **host}), flush=True)
    if args.naive_n:
        lines.append(measure_naive(args.naive_n, args.naive_steps, max(args.threads),
                                   max(1, min(args.repeats, 3))))
        print(json.dumps({**lines[-1], **host}), flush=True)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        with open(args.out, "a") as f:
            for line in lines:
                f.write(json.dumps({**line, **host, "date": time.strftime("%Y-%m-%dT%H:%M:%S")}) + "\n")


if __name__ == "__main__":
    main()
