"""Stability maps: a gathered sweep folder → `stability_map.nc` and one heat map per scene × model,
with the predicted edges of the time step drawn on it.

    python -m sphsweep.analysis.stability_maps DIR   (the gather runs it itself when
                                                      expect_divergence is set, as
                                                      +experiment=stability does)

Each case is classified by how it ended: stable (completed), diverged (the solver's guard that
fired — non-finite, runaway speed, compression, left the domain, dt collapse, kinetic-energy
runaway — and the time it fired), or failed (an exception: not a result, and the sweep exits 1).

Each case's predicted limits (analysis/stability_theory.py: the adaptive step's CFL, viscous and
force limits at rest and with the flow, the von Neumann limit dt_linear, the predicted edges on the
safety axis) come from the case rebuilt from the `resolved` attribute of its diagnostics.nc: the
scene, its parameters, every model field and μ, the values its results are keyed by (app/config.py
RunConfig.resolved), so the rebuild needs no config library. The measured edge (safety_stable_max,
safety_diverged_min) can be held against them.
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import xarray as xr

from ..core.models import Model
from ..core.params import STATUS_REASONS
from ..io.dataset import find_cases, gather, write_atomic
from ..scenes import get_scene
from .stability_theory import PREDICTED, predict

STEP_AXES = ("model_safety", "model_dt")  # the time-step axis of a map, in this order of preference
STIFFNESS_AXES = ("model_c0_factor", "model_gas_k")
# Status classes in the map (variable `status_class`).
CLASSES = {"not_run": -1, "stable": 0, "diverged": 1, "failed": 2}
REASON_CODES = {v: k for k, v in STATUS_REASONS.items()}
SHORT_REASONS = {1: "non-finite", 2: "runaway speed", 3: "compression", 4: "left domain",
                 5: "dt collapse", 6: "KE runaway"}


def case_prediction(attrs: dict) -> dict:
    """Predictions for a case from its diagnostics.nc attributes; {} if it cannot be rebuilt."""
    try:
        resolved = json.loads(attrs["resolved"])
        model = Model(**resolved["model"])
        # JSON turned the scene's tuples (nozzle positions, say) into lists.
        scene_params = {k: tuple(v) if isinstance(v, list) else v
                        for k, v in resolved["scene_params"].items()}
        case = get_scene(resolved["scenario"]).build(model, float(resolved["viscosity"]), **scene_params)
    except Exception:  # an old or foreign case: the map still shows what the case did
        return {}
    return predict(model, case.params, case.info)


def _case_attrs(path: Path) -> dict:
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return dict(ds.attrs)


def expects_divergence(sweep_dir: Path) -> bool:
    """True when every case under sweep_dir was run with `expect_divergence: true`."""
    import yaml

    paths = find_cases(sweep_dir)
    if not paths:
        return False
    for p in paths:
        try:
            cfg = yaml.safe_load(_case_attrs(p).get("config", "")) or {}
        except (OSError, ValueError, yaml.YAMLError):
            return False
        if not cfg.get("expect_divergence", False):
            return False
    return True


def step_axis(dims) -> str | None:
    """The map's time-step axis: model_safety, else model_dt, else None."""
    return next((a for a in STEP_AXES if a in dims), None)


def stability_map(sweep_dir: Path, sweep: xr.Dataset | None = None) -> xr.Dataset:
    """The stability map of a gathered sweep folder (sweep.nc is gathered first if missing).

    Over the sweep's own dimensions: status_class, reason, reason_code, t_diverged (s and in
    units of √(L/g)), steps, wall time, peak compression and speed; every PREDICTED variable; and,
    over the dimensions without the time-step axis, the measured edge on it.
    """
    sweep_dir = Path(sweep_dir)
    if sweep is None:
        nc = sweep_dir / "sweep.nc"
        newest = max((p.stat().st_mtime for p in find_cases(sweep_dir)), default=0.0)
        if nc.exists() and nc.stat().st_mtime >= newest:
            with xr.open_dataset(nc, engine="netcdf4") as f:
                sweep = f.load()
        else:
            sweep = gather(sweep_dir, nc)
    if "model" not in sweep.dims:
        # A one-model sweep keeps model as a scalar coordinate (io/dataset.gather); a map is per
        # scene × model, so here it is a dimension again.
        sweep = sweep.expand_dims("model").transpose("scenario", "viscosity", "model", ...)
    dims = list(sweep["status"].dims)
    shape = [sweep.sizes[d] for d in dims]
    coords = {d: sweep[d].values for d in dims}
    status = sweep["status"].values.astype(str)
    reason = sweep["reason"].values.astype(str)
    cls = np.full(shape, CLASSES["not_run"], dtype=np.int8)
    cls[status == "completed"] = CLASSES["stable"]
    cls[status == "diverged"] = CLASSES["diverged"]
    cls[status == "failed"] = CLASSES["failed"]
    code = np.full(shape, -1, dtype=np.int8)
    for text, c in REASON_CODES.items():
        code[(reason == text) & (cls == CLASSES["diverged"])] = c
    code[cls == CLASSES["stable"]] = 0
    t_end = sweep["end_time_reached"].values
    t_div = np.where(cls == CLASSES["diverged"], t_end, np.nan)

    out = {
        "status_class": (cls, {"long_name": "how the case ended",
                               "flag_values": np.array(list(CLASSES.values()), dtype=np.int8),
                               "flag_meanings": " ".join(CLASSES)}),
        "reason": (np.where(cls == CLASSES["stable"], "", reason), {"long_name": "why the solver stopped the case"}),
        "reason_code": (code, {"long_name": "the solver's status code (core/params.py STATUS_REASONS); "
                                            "0 stable, -1 not run or failed",
                               "flag_values": np.array(sorted(STATUS_REASONS), dtype=np.int8),
                               "flag_meanings": " ".join(STATUS_REASONS[k].split()[0] for k in sorted(STATUS_REASONS))}),
        "t_diverged": (t_div, {"long_name": "simulated time at which the case diverged", "units": "s"}),
        "end_time_reached": (t_end, {"long_name": "simulated time reached", "units": "s"}),
        "steps": (sweep["total_steps"].values, {"long_name": "time steps taken", "units": "1"}),
        "wall_time": (sweep["total_wall_time"].values, {"long_name": "wall-clock time of the case", "units": "s"}),
    }
    if "wall_catches" in sweep:
        out["wall_catches"] = (sweep["wall_catches"].values,
                               {"long_name": "fluid particles the wall backstop put back (core/boundary.py)", "units": "1"})
    for name, var, long_name, units in (("density_error_peak", "density_error_max", "peak of max |rho - rho0|/rho0 over the run", "1"),
                                        ("max_speed_peak", "max_speed", "peak fluid speed over the run", "model velocity unit")):
        if var in sweep:
            out[name] = (sweep[var].max("time", skipna=True).values, {"long_name": long_name, "units": units})

    # Predictions, case by case, from each case's own resolved config.
    pred = {k: np.full(shape, np.nan) for k in PREDICTED}
    limit = np.full(shape, "", dtype=object)
    for path in find_cases(sweep_dir):
        attrs = _case_attrs(path)
        cc = json.loads(attrs.get("sweep_coords", "{}"))
        try:
            idx = tuple(int(np.flatnonzero(coords[d] == cc.get(d, ""))[0]) for d in dims)
        except IndexError:
            continue
        p = case_prediction(attrs)
        for k in PREDICTED:
            if k in p:
                pred[k][idx] = p[k]
        limit[idx] = p.get("limit_at_rest", "")
    for k, (long_name, units) in PREDICTED.items():
        out[k] = (pred[k], {"long_name": long_name, "units": units})
    out["limit_at_rest"] = (limit.astype(str), {"long_name": "which limit sets the adaptive step at rest: cfl, viscous or force"})
    out["t_diverged_scaled"] = (t_div / pred["time_scale"], {"long_name": "t_diverged in units of sqrt(L/g)", "units": "1"})
    out["predicted_stable"] = (np.where(np.isfinite(pred["step_over_linear"]),
                                        (pred["step_over_linear"] <= 1.0).astype(float), np.nan),
                               {"long_name": "1 if the case's step at rest is within dt_linear", "units": "1"})
    ds = xr.Dataset({k: (dims, v, a) for k, (v, a) in out.items()}, coords={d: sweep[d] for d in dims})
    for name in sweep.coords:
        if name not in ds.coords and sweep[name].ndim == 0:
            ds = ds.assign_coords({name: sweep[name]})

    axis = step_axis(dims)
    if axis is not None:
        ds = _measured_edge(ds, axis)
    ds.attrs = {
        "title": "sphsweep stability map",
        "sweep_dir": str(sweep_dir),
        "step_axis": axis or "",
        "stiffness_axes": " ".join(a for a in STIFFNESS_AXES if a in dims),
        "dimensions": json.dumps(dims),
        "method": "status from each case's guards; dt_linear from a von Neumann analysis of the "
                  "linearised operators on the initial lattice (sphsweep/analysis/stability_theory.py)",
        "summary": summary(ds),
    }
    return ds


def _measured_edge(ds: xr.Dataset, axis: str) -> xr.Dataset:
    """safety_stable_max / safety_diverged_min (or dt_…): the largest step value up to which every
    run case of a column is stable, and the smallest at which one diverged."""
    cls = ds["status_class"].transpose(axis, ...)
    vals = ds[axis].values.astype(float)
    order = np.argsort(vals)
    c = cls.values[order]
    n = c.shape[0]
    stable_max = np.full(c.shape[1:], np.nan)
    diverged_min = np.full(c.shape[1:], np.nan)
    broken = np.zeros(c.shape[1:], dtype=bool)
    for i in range(n):
        is_div = c[i] == CLASSES["diverged"]
        is_ok = c[i] == CLASSES["stable"]
        newly = is_div & np.isnan(diverged_min)
        diverged_min[newly] = vals[order][i]
        broken |= is_div
        stable_max[is_ok & ~broken] = vals[order][i]
    prefix = "safety" if axis == "model_safety" else "dt"
    other = [d for d in cls.dims if d != axis]
    unit = "1" if axis == "model_safety" else "s"
    ds[f"{prefix}_stable_max"] = (other, stable_max, {
        "long_name": f"largest {axis} up to which every case of the column is stable", "units": unit})
    ds[f"{prefix}_diverged_min"] = (other, diverged_min, {
        "long_name": f"smallest {axis} at which a case of the column diverged", "units": unit})
    return ds


def summary(ds: xr.Dataset) -> str:
    """A few lines per scene × model: cells stable / diverged, the reasons, and the edges."""
    axis = step_axis(ds["status_class"].dims)
    lines = []
    for s in np.atleast_1d(ds["scenario"].values):
        for m in np.atleast_1d(ds["model"].values):
            sub = ds.sel(scenario=s, model=m)
            cls = sub["status_class"].values
            run = cls >= 0
            if not run.any():
                continue
            n_ok, n_div, n_fail = (int((cls == CLASSES[k]).sum()) for k in ("stable", "diverged", "failed"))
            line = f"{s}/{m}: {n_ok} stable, {n_div} diverged, {n_fail} failed of {int(run.sum())}"
            if n_div:
                codes, counts = np.unique(sub["reason_code"].values[cls == CLASSES["diverged"]], return_counts=True)
                line += " (" + ", ".join(f"{SHORT_REASONS.get(int(c), c)} {n}" for c, n in zip(codes, counts)) + ")"
            if axis == "model_safety":
                low = sub.where(sub[axis] <= 1.0)["status_class"].values
                low = low[np.isfinite(low)]
                if low.size:
                    line += (f"; safety <= 1: {int((low == 0).sum())} of {int((low >= 0).sum())} stable")
                edge = sub["safety_edge_rest"].values
                meas_ok = sub["safety_stable_max"].values
                meas_div = sub["safety_diverged_min"].values
                line += (f"; predicted edge {np.nanmin(edge):.3g}–{np.nanmax(edge):.3g} (rest), "
                         f"{np.nanmin(sub['safety_edge_flow'].values):.3g}–{np.nanmax(sub['safety_edge_flow'].values):.3g} (flow)"
                         if np.isfinite(edge).any() else "")
                if np.isfinite(meas_div).any():
                    line += f"; first divergence at safety {np.nanmin(meas_div):g}–{np.nanmax(meas_div):g}"
                if np.isfinite(meas_ok).any():
                    line += f"; stable up to {np.nanmin(meas_ok):g}–{np.nanmax(meas_ok):g}"
            lines.append(line)
    return "\n".join(lines)


def write_map(sweep_dir: Path, sweep: xr.Dataset | None = None) -> list[Path]:
    """Write sweep_dir/stability_map.nc and stability_<scene>_<model>.png; the paths written."""
    from . import plots  # here, not above: plots imports this module, and a map needs no matplotlib

    sweep_dir = Path(sweep_dir)
    ds = stability_map(sweep_dir, sweep)
    out = sweep_dir / "stability_map.nc"
    write_atomic(ds, out)  # text as char arrays, as every file the project writes
    paths = [out]
    for s in np.atleast_1d(ds["scenario"].values):
        for m in np.atleast_1d(ds["model"].values):
            p = plots.stability_map_figure(ds, str(s), str(m), sweep_dir / f"stability_{s}_{m}.png")
            if p is not None:
                paths.append(p)
    print(ds.attrs["summary"])
    return paths


def main(argv=None):
    ap = argparse.ArgumentParser(description="Write DIR/stability_map.nc and a heat map per scene × "
                                             "model from a sweep folder (gathered first if needed)")
    ap.add_argument("sweep_dir", type=Path)
    args = ap.parse_args(argv)
    d = args.sweep_dir
    if not d.is_dir():
        print(f"sphsweep.analysis.stability_maps: error: sweep_dir={str(d)!r} is not allowed; "
              "allowed: a folder holding case folders with diagnostics.nc", file=sys.stderr)
        sys.exit(2)
    if not find_cases(d):
        print(f"sphsweep.analysis.stability_maps: error: sweep_dir={str(d)!r} holds no case "
              "(no */diagnostics.nc)", file=sys.stderr)
        sys.exit(2)
    for p in write_map(d):
        print(f"written: {p}")


if __name__ == "__main__":
    main()
