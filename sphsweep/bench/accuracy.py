"""`python -m sphsweep.bench.accuracy`: resolution ladders of the validation scenes, both models.

For each validation scene it runs one Hydra multirun (`python -m sphsweep +scenario=NAME
scenario.n_particles=… model=wcsph,paper -m`, so any launcher works: `--launcher joblib`), reads
the gathered sweep.nc, and writes, into --out (default outputs/accuracy):

- accuracy.nc: error, spacing, particles, wall time, steps and status over (scene, model, level),
  and the observed convergence order over (scene, model) (least-squares slope of log error
  against log spacing) and between successive levels; and each operator's error and order
  against manufactured fields (analysis/verification.py), over (operator, operators, jitter,
  op_level);
- accuracy.md: the same as a markdown table (docs/accuracy.md's), printed too;
- the scenes' figures against their references (one sweep folder per scene).

The dataset, orders and table are analysis/accuracy.py's; this module runs the ladders.

Each level halves the spacing (4 × the particles). `--quick` runs the two coarsest levels of the
ladder at a tenth of the run time, to check the driver (tests/pipeline/test_accuracy.py).
"""

import argparse
import json
import subprocess
import sys
from pathlib import Path

import xarray as xr

from ..analysis.accuracy import collect, table
from ..analysis.verification import LEVELS, operator_orders, operator_table

# Fluid particles per level (each a factor 2 finer in spacing); the middle level is the scene's
# default. The accuracy targets (analysis/accuracy.py TARGETS) are stated at ≤ 5,000 (martin_moyce)
# and 50 × 50 (taylor_green).
LADDERS = {
    "martin_moyce": (312, 1250, 5000),
    "hydrostatic": (100, 400, 1600),
    "taylor_green": (625, 2500, 10000),
    "poiseuille": (100, 400, 1600),
    "mms": (400, 1600, 6400),
    "mms_walls": (400, 1600, 6400),
}
# A ladder that runs a scene with overrides: its name -> (scene, overrides).
VARIANTS = {"mms_walls": ("mms", ("scenario.walls=true",))}
MODELS = ("wcsph", "paper")


def run_ladder(scene: str, out: Path, models=MODELS, levels=None, extra=(), launcher=None) -> Path:
    """One multirun over the ladder `scene` (a scene, or a name in VARIANTS) × models into
    out/scene; returns that folder."""
    levels = levels or LADDERS[scene]
    sweep_dir = out / scene
    scenario, overrides = VARIANTS.get(scene, (scene, ()))
    extra = (*overrides, *extra)
    cmd = [sys.executable, "-m", "sphsweep", f"+scenario={scenario}",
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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("outputs/accuracy"))
    ap.add_argument("--scenes", default=",".join(LADDERS), help="comma-separated validation scenes")
    ap.add_argument("--models", default=",".join(MODELS))
    ap.add_argument("--launcher", default=None, help="a Hydra launcher, e.g. joblib")
    ap.add_argument("--quick", action="store_true", help="two coarsest levels, a tenth of the run time")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a Hydra override for every ladder, e.g. --set model.cfl=0.25 (repeatable)")
    args = ap.parse_args(argv)
    bad_set = [o for o in args.set if "=" not in o or o.startswith("=")]
    if bad_set:
        print(f"sphsweep.bench.accuracy: error: --set={bad_set[0]!r} is not allowed; allowed: "
              "KEY=VALUE, a Hydra override such as model.cfl=0.25", file=sys.stderr)
        return 2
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

            extra = [f"scenario.duration={get_scene(VARIANTS.get(scene, (scene,))[0]).defaults['duration'] / 10:g}"]
            if scene == "hydrostatic":
                extra.append(f"scenario.ramp={get_scene(scene).defaults['ramp'] / 20:g}")
        results[scene] = run_ladder(scene, args.out, models, levels, [*extra, *args.set], args.launcher)
    from ..io.dataset import write_atomic

    ds = collect(results, LADDERS, MODELS,
                 " ".join(["python -m sphsweep.bench.accuracy", *sys.argv[1:]]))
    # Each operator's order against a manufactured field (analysis/verification.py), beside the
    # whole scheme's ladders.
    ops = operator_orders(levels=LEVELS[:2] if args.quick else LEVELS)
    ds = xr.merge([ds, ops], combine_attrs="drop_conflicts")
    write_atomic(ds, args.out / "accuracy.nc")
    md = table(ds) + "\n\nOperators against manufactured fields (wcsph kernel and h/dx):\n\n" + operator_table(ops)
    (args.out / "accuracy.md").write_text(md + "\n")
    print(md)
    print(f"\naccuracy: {args.out / 'accuracy.nc'}, {args.out / 'accuracy.md'}")
    print(json.dumps({str(s): {str(m): float(ds["order"].sel(scene=s, model=m)) for m in ds["model"].values}
                      for s in ds["scene"].values}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
