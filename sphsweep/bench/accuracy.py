"""`python -m sphsweep.bench.accuracy`: resolution ladders of the validation scenes, both models.

For each validation scene it runs one Hydra multirun (`python -m sphsweep +scenario=NAME
scenario.n_particles=… model=wcsph,paper -m`, so any launcher works: `--launcher joblib`), reads
the gathered sweep.nc, and writes, into --out (default outputs/accuracy):

- accuracy.nc: error, spacing, particles, wall time, steps and status over (scene, model, level),
  and the observed convergence order over (scene, model) (least-squares slope of log error
  against log spacing) and between successive levels;
- accuracy.md: the same as a markdown table (the README's), printed too;
- the scenes' figures against their references (one sweep folder per scene).

Each level halves the spacing (4 × the particles). `--quick` runs the two coarsest levels of the
ladder at a tenth of the run time, to check the driver (tests/pipeline/test_accuracy.py).
"""

import argparse
import json
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

# Fluid particles per level (each a factor 2 finer in spacing); the middle level is the scene's
# default. The accuracy targets are stated at ≤ 5,000 (martin_moyce) and 50 × 50 (taylor_green).
LADDERS = {
    "martin_moyce": (312, 1250, 5000),
    "hydrostatic": (100, 400, 1600),
    "taylor_green": (625, 2500, 10000),
    "poiseuille": (100, 400, 1600),
}
TARGETS = {  # scene: (summary name, target, what it is)
    "martin_moyce": ("front_error_mean", 0.05, "surge-front mean relative error, T ≤ 3"),
    "hydrostatic": ("hydrostatic_error_max", 0.01, "max pressure error / (ρ0 g H)"),
    "taylor_green": ("ke_decay_rate_error", 0.02, "kinetic-energy decay-rate relative error, Re = 100"),
    "poiseuille": ("profile_error_steady", 0.01, "steady profile L∞ error / u_max"),
}
MODELS = ("wcsph", "paper")


def run_ladder(scene: str, out: Path, models=MODELS, levels=None, extra=(), launcher=None) -> Path:
    """One multirun over the scene's ladder × models into out/scene; returns that folder."""
    levels = levels or LADDERS[scene]
    sweep_dir = out / scene
    cmd = [sys.executable, "-m", "sphsweep", f"+scenario={scene}",
           "scenario.n_particles=" + ",".join(str(n) for n in levels),
           "model=" + ",".join(models), "recording=false", "progress=false",
           f"hydra.sweep.dir={sweep_dir}", *extra, "-m"]
    if launcher:
        cmd.insert(-1, f"hydra/launcher={launcher}")
    print("+", " ".join(cmd[1:]), flush=True)
    # A diverged case makes the sweep exit 1; it is still a result of the ladder.
    subprocess.run(cmd, check=False)
    if not (sweep_dir / "sweep.nc").exists():
        raise RuntimeError(f"{scene}: the sweep wrote no {sweep_dir / 'sweep.nc'}")
    return sweep_dir


def orders(dx: np.ndarray, err: np.ndarray) -> tuple[float, np.ndarray]:
    """(least-squares order over the ladder, orders between successive levels) from e ∝ dx^p."""
    ok = np.isfinite(err) & (err > 0) & np.isfinite(dx)
    pair = np.full(dx.size, np.nan)
    for i in range(1, dx.size):
        if ok[i] and ok[i - 1]:
            pair[i] = math.log(err[i - 1] / err[i]) / math.log(dx[i - 1] / dx[i])
    if ok.sum() < 2:
        return math.nan, pair
    return float(np.polyfit(np.log(dx[ok]), np.log(err[ok]), 1)[0]), pair


def collect(results: dict) -> "xarray.Dataset":
    """The accuracy dataset from {scene: sweep folder}: each case's own diagnostics.nc attributes."""
    import xarray as xr

    from ..io.dataset import find_cases

    scenes = list(results)
    n_lev = max(len(LADDERS[s]) for s in scenes)
    shape = (len(scenes), len(MODELS), n_lev)
    fields = {k: np.full(shape, np.nan) for k in
              ("error", "spacing", "n_fluid", "wall_time", "steps", "particle_steps")}
    status = np.full(shape, "", dtype=object)
    order = np.full(shape[:2], np.nan)
    pairwise = np.full(shape, np.nan)
    for i, scene in enumerate(scenes):
        for path in find_cases(results[scene]):
            with xr.open_dataset(path, engine="netcdf4") as f:
                at = dict(f.attrs)
            coords = json.loads(at["sweep_coords"])
            n = coords.get("scenario_n_particles")
            if at.get("model") not in MODELS or n not in LADDERS[scene]:
                continue
            j, k = MODELS.index(at["model"]), LADDERS[scene].index(n)
            status[i, j, k] = str(at.get("status", "failed"))
            fields["error"][i, j, k] = float(at.get(TARGETS[scene][0], math.nan))
            fields["spacing"][i, j, k] = float(at.get("info_dx", math.nan))
            fields["n_fluid"][i, j, k] = float(at.get("info_n_fluid", math.nan))
            fields["wall_time"][i, j, k] = float(at.get("wall_s", math.nan))
            fields["steps"][i, j, k] = float(at.get("steps", math.nan))
            fields["particle_steps"][i, j, k] = float(at.get("particle_steps", math.nan))
        for j in range(len(MODELS)):
            order[i, j], pairwise[i, j] = orders(fields["spacing"][i, j], fields["error"][i, j])
    dims = ("scene", "model", "level")
    ds = xr.Dataset(
        {
            "error": (dims, fields["error"], {"long_name": "the scene's target error (see target_name)"}),
            "spacing": (dims, fields["spacing"], {"long_name": "particle spacing", "units": "m"}),
            "n_fluid": (dims, fields["n_fluid"], {"long_name": "fluid particles"}),
            "wall_time": (dims, fields["wall_time"], {"long_name": "case wall time, compile included", "units": "s"}),
            "steps": (dims, fields["steps"], {"long_name": "time steps"}),
            "particle_steps": (dims, fields["particle_steps"], {"long_name": "fluid particle-steps"}),
            "status": (dims, status.astype(str)),
            "order": (("scene", "model"), order, {"long_name": "observed convergence order, least squares over the ladder"}),
            "order_pairwise": (dims, pairwise, {"long_name": "observed order between this level and the previous"}),
            "target": (("scene",), np.array([TARGETS[s][1] for s in scenes])),
            "target_name": (("scene",), np.array([TARGETS[s][0] for s in scenes])),
        },
        coords={"scene": scenes, "model": list(MODELS), "level": np.arange(n_lev)},
        attrs={"title": "sphsweep accuracy ladders", "created": time.strftime("%Y-%m-%d %H:%M:%S"),
               "command": " ".join(["python -m sphsweep.bench.accuracy", *sys.argv[1:]])},
    )
    return ds


def table(ds) -> str:
    """The markdown table of the ladders."""
    lines = ["| scene | target | model | particles | spacing | error | order | wall (s) | status |",
             "|---|---|---|---:|---:|---:|---:|---:|---|"]
    for s in ds["scene"].values:
        name, target, what = TARGETS[str(s)]
        for m in ds["model"].values:
            c = ds.sel(scene=s, model=m)
            for k in c["level"].values:
                n = c["n_fluid"].sel(level=k).values
                if not np.isfinite(n):
                    continue
                e = float(c["error"].sel(level=k))
                p = float(c["order_pairwise"].sel(level=k))
                lines.append(
                    f"| {s} | {name} ≤ {target:g} | {m} | {int(n):,} | {float(c['spacing'].sel(level=k)):.4g} "
                    f"| {e:.3g}{' ✓' if e <= target else ''} | {'' if not np.isfinite(p) else f'{p:.2f}'} "
                    f"| {float(c['wall_time'].sel(level=k)):.1f} | {c['status'].sel(level=k).values} |")
            lines.append(f"| {s} | | {m} | least-squares order | | | {float(c['order']):.2f} | | |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("outputs/accuracy"))
    ap.add_argument("--scenes", default=",".join(LADDERS), help="comma-separated validation scenes")
    ap.add_argument("--models", default=",".join(MODELS))
    ap.add_argument("--launcher", default=None, help="a Hydra launcher, e.g. joblib")
    ap.add_argument("--quick", action="store_true", help="two coarsest levels, a tenth of the run time")
    args = ap.parse_args(argv)
    scenes = [s for s in args.scenes.split(",") if s]
    unknown = [s for s in scenes if s not in LADDERS]
    if unknown:
        print(f"sphsweep.bench.accuracy: error: --scenes={unknown[0]!r} is not allowed; allowed: "
              f"{sorted(LADDERS)}", file=sys.stderr)
        return 2
    models = tuple(m for m in args.models.split(",") if m)
    bad = [m for m in models if m not in MODELS]
    if bad:
        print(f"sphsweep.bench.accuracy: error: --models={bad[0]!r} is not allowed; allowed: "
              f"{list(MODELS)}", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    results = {}
    for scene in scenes:
        levels = LADDERS[scene][:2] if args.quick else None
        extra = []
        if args.quick:
            from ..scenes import get_scene

            extra = [f"scenario.duration={get_scene(scene).defaults['duration'] / 10:g}"]
            if scene == "hydrostatic":
                extra.append(f"scenario.ramp={get_scene(scene).defaults['ramp'] / 20:g}")
        results[scene] = run_ladder(scene, args.out, models, levels, extra, args.launcher)
    from ..io.dataset import write_atomic

    ds = collect(results)
    write_atomic(ds, args.out / "accuracy.nc")
    md = table(ds)
    (args.out / "accuracy.md").write_text(md + "\n")
    print(md)
    print(f"\naccuracy: {args.out / 'accuracy.nc'}, {args.out / 'accuracy.md'}")
    print(json.dumps({str(s): {str(m): float(ds["order"].sel(scene=s, model=m)) for m in ds["model"].values}
                      for s in ds["scene"].values}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
