"""`python -m sphsweep.gather DIR`: gather a sweep folder into DIR/sweep.nc, draw its figures, and
print the per-case summary. Exits 1 when any case failed or diverged, except that in a sweep whose
cases were run with `expect_divergence: true` (+experiment=stability) a diverged case is a result:
there it exits 1 only for a failed case, and also writes the stability map (sphsweep/stability.py)."""

import argparse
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
        rows.append(f"{label[:48]:48s} {status:10s} {float(case['end_time_reached']):12.4g} "
                    f"{int(case['total_steps']):8d} {float(case['total_wall_time']):9.2f} {ke_last:15.4g}")
        if status != "completed":
            bad.append((status, f"{label}: {status} ({case['reason'].values})"))
    return "\n".join([header] + rows), bad


def gather_and_report(sweep_dir: Path, expect_divergence: bool | None = None) -> int:
    """Gather, draw, print; the exit code. expect_divergence None: read it from the cases' configs."""
    from .app import plots
    from .io.dataset import gather

    sweep_dir = Path(sweep_dir)
    if sweep_dir.exists() and not sweep_dir.is_dir():
        print(f"sphsweep.gather: error: sweep_dir={str(sweep_dir)!r} is a file; allowed: a folder "
              "holding case folders with diagnostics.nc", file=sys.stderr)
        return 2
    try:
        sweep = gather(sweep_dir, sweep_dir / "sweep.nc")
    except FileNotFoundError as e:
        print(f"sphsweep.gather: error: {e}", file=sys.stderr)
        return 2
    figures = []
    drawers = [lambda: plots.snapshots_grid(sweep, sweep_dir / "fig1_snapshots.png"),
               lambda: plots.kinetic_energy(sweep, sweep_dir / "kinetic_energy.png"),
               lambda: plots.dam_front(sweep, sweep_dir / "dam_front.png"),
               lambda: plots.validation_figures(sweep, sweep_dir)]
    for draw in drawers:
        # A figure that cannot be drawn (a sweep written by an older version, say) costs that
        # figure, never the summary or the exit code.
        try:
            made = draw()
        except Exception as e:  # noqa: BLE001
            print(f"sphsweep.gather: warning: a figure failed: {type(e).__name__}: {e}", file=sys.stderr)
            continue
        figures += made if isinstance(made, list) else [made]
    table, bad = summary_table(sweep)
    print(table)
    print(f"\nsweep: {sweep_dir / 'sweep.nc'}")
    for f in figures:
        if f is not None:
            print(f"figure: {f}")
    if next(sweep_dir.rglob("particles.rrd"), None) is not None:
        print(f"recordings: {sweep_dir}/**/particles.rrd  (open one with: rerun <file>)")
    if expect_divergence is None:
        from .stability import expects_divergence

        expect_divergence = expects_divergence(sweep_dir)
    if expect_divergence:
        from .stability import write_map

        for f in write_map(sweep_dir, sweep):
            print(f"stability map: {f}")
        diverged = [b for st, b in bad if st == "diverged"]
        if diverged:
            print(f"\n{len(diverged)} case(s) diverged (results of this sweep: expect_divergence=true)")
        bad = [(st, b) for st, b in bad if st != "diverged"]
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
