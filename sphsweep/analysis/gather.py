"""`python -m sphsweep.analysis.gather DIR`: gather a sweep folder into DIR/sweep.nc, draw its
figures, and print the per-case summary. Exits 1 when any case failed or diverged, except that in a
sweep whose cases were run with `expect_divergence: true` (+experiment=stability) a diverged case is
a result: there it exits 1 only for a failed case, and also writes the stability map
(analysis/stability_maps.py)."""

import argparse
import json
import math
import sys
from pathlib import Path


def summary_table(sweep) -> tuple[str, list[tuple[str, str]]]:
    dims = list(sweep["status"].dims)
    st = sweep["status"].stack(case=dims)
    rows, bad = [], []
    header = f"{'case':48s} {'status':10s} {'sim time (s)':>12s} {'steps':>8s} {'wall (s)':>9s} {'final KE (J/m)':>15s}"
    for i in range(st.sizes["case"]):
        sel = {d: st["case"].values[i][j] for j, d in enumerate(dims)}
        status = str(sweep["status"].sel(sel).values)
        if not status:
            continue
        case = sweep.sel(sel)
        ke = case["kinetic_energy"].dropna("time")
        name = str(case["case_dir"].values) or "/".join(f"{k}={v}" for k, v in sel.items())
        label = "/".join(f"{v}" if k == "scenario" else f"{k}={v}" for k, v in sel.items())
        ke_last = float(ke.values[-1]) if ke.size else math.nan
        steps = float(case["total_steps"])
        rows.append(f"{label[:48]:48s} {status:10s} {float(case['end_time_reached']):12.4g} "
                    f"{'-' if math.isnan(steps) else int(steps):>8} {float(case['total_wall_time']):9.2f} "
                    f"{ke_last:15.4g}")
        if status != "completed":
            bad.append((status, f"{label}: {status} ({case['reason'].values})"))
    return "\n".join([header] + rows), bad


GATHERED = ".sweeps/gathered.json"  # what the last gather wrote: sweep.nc and its figures


def remove_gathered(sweep_dir: Path) -> None:
    """Remove sweep.nc and the figures of the last gather (a new sweep starts, or a gather
    failed): no stale file may look like the result of the sweep just run."""
    sweep_dir = Path(sweep_dir)
    listed = sweep_dir / GATHERED
    files = [sweep_dir / "sweep.nc"]
    try:
        files += [Path(f) for f in json.loads(listed.read_text()).get("files", [])]
    except (OSError, ValueError):
        pass
    for f in files:
        if f.is_file():
            f.unlink()
    listed.unlink(missing_ok=True)


def gather_and_report(sweep_dir: Path, expect_divergence: bool | None = None,
                      sweep_id: str | None = None) -> int:
    """Gather, draw, print; the exit code (0 all well, 1 a case failed or diverged, 2 the gather
    itself failed: one line on stderr, and no sweep.nc left behind).

    sweep_id: the sweep whose cases to gather (its manifest, io/manifest.py); None: the newest
    sweep launched into the folder, or every case in it when it has no manifest.
    expect_divergence None: read it from the cases' configs.
    """
    from filelock import FileLock

    from ..io import manifest

    sweep_dir = Path(sweep_dir)
    if sweep_dir.exists() and not sweep_dir.is_dir():
        print(f"sphsweep.analysis.gather: error: sweep_dir={str(sweep_dir)!r} is a file; allowed: a folder "
              "holding case folders with diagnostics.nc", file=sys.stderr)
        return 2
    if not sweep_dir.is_dir():
        print(f"sphsweep.analysis.gather: error: sweep_dir={str(sweep_dir)!r} does not exist; allowed: a "
              "folder holding case folders with diagnostics.nc", file=sys.stderr)
        return 2
    try:
        # One gather at a time per folder (two sweeps launched together); with the lock held any
        # temporary sweep.nc is a dead gather's (kill -9) and goes.
        with FileLock(str(sweep_dir / ".sweep.lock")):
            for tmp in sweep_dir.glob(".sweep.nc.tmp-*"):
                tmp.unlink(missing_ok=True)
            return _gather_and_report(sweep_dir, expect_divergence, sweep_id, manifest)
    except Exception as e:  # noqa: BLE001 - one clear line, never a traceback or a stale sweep.nc
        try:
            remove_gathered(sweep_dir)
        except OSError:
            pass
        print(f"sphsweep.analysis.gather: error: could not gather {sweep_dir}: {type(e).__name__}: {e}",
              file=sys.stderr)
        return 2


def _gather_and_report(sweep_dir: Path, expect_divergence, sweep_id, manifest) -> int:
    from . import plots
    from ..io.dataset import gather

    folder = sweep_dir / manifest.FOLDER / sweep_id if sweep_id else manifest.latest_sweep(sweep_dir)
    entries = manifest.read_entries(folder) if folder is not None else None
    try:
        sweep = gather(sweep_dir, sweep_dir / "sweep.nc", entries)
    except FileNotFoundError as e:
        print(f"sphsweep.analysis.gather: error: {e}", file=sys.stderr)
        return 2
    figures = []
    drawers = [lambda: plots.snapshot_figures(sweep, sweep_dir),
               lambda: plots.kinetic_energy(sweep, sweep_dir / "kinetic_energy.png"),
               lambda: plots.density_error(sweep, sweep_dir / "density_error.png"),
               lambda: plots.dam_front(sweep, sweep_dir / "dam_front.png"),
               lambda: plots.validation_figures(sweep, sweep_dir)]
    for draw in drawers:
        # A figure that cannot be drawn (a sweep written by an older version, say) costs that
        # figure, never the summary or the exit code.
        try:
            made = draw()
        except Exception as e:  # noqa: BLE001
            print(f"sphsweep.analysis.gather: warning: a figure failed: {type(e).__name__}: {e}", file=sys.stderr)
            continue
        figures += made if isinstance(made, list) else [made]
    table, bad = summary_table(sweep)
    print(table)
    if folder is not None:
        print(f"\nsweep {folder.name}: {len(entries)} job(s), {int(sweep.attrs['n_cases'])} case(s)")
    print(f"\nsweep: {sweep_dir / 'sweep.nc'}")
    for f in figures:
        if f is not None:
            print(f"figure: {f}")
    if next(sweep_dir.rglob("particles.rrd"), None) is not None:
        print(f"recordings: {sweep_dir}/**/particles.rrd  (open one with: rerun <file>)")
    if expect_divergence is None:
        from .stability_maps import expects_divergence

        expect_divergence = expects_divergence(sweep_dir)
    if expect_divergence:
        from .stability_maps import write_map

        for f in write_map(sweep_dir, sweep):
            figures.append(f)
            print(f"stability map: {f}")
        diverged = [b for st, b in bad if st == "diverged"]
        if diverged:
            print(f"\n{len(diverged)} case(s) diverged (results of this sweep: expect_divergence=true)")
        bad = [(st, b) for st, b in bad if st != "diverged"]
    manifest.write_json_atomic(sweep_dir / GATHERED, dict(
        sweep=folder.name if folder is not None else "", files=[str(f) for f in figures if f is not None]))
    if bad:
        print(f"\n{len(bad)} case(s) did not complete:", file=sys.stderr)
        for _, b in bad:
            print("  " + b, file=sys.stderr)
        return 1
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep_dir", type=Path)
    args = ap.parse_args(argv)
    sys.exit(gather_and_report(args.sweep_dir))


if __name__ == "__main__":
    main()
