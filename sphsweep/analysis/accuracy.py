"""Accuracy ladders summarised: each validation case's error against its spacing, the observed
convergence order (e ∝ dx^p) over the ladder and between successive levels, and the markdown
table of docs/accuracy.md. The ladders themselves are run by bench/accuracy.py."""

import json
import math
import time

import numpy as np
import xarray as xr

from ..io.dataset import find_cases

TARGETS = {  # scene: (summary name, target, what it is)
    "martin_moyce": ("front_error_mean", 0.05, "surge-front mean relative error, T ≤ 3"),
    "hydrostatic": ("hydrostatic_error_max", 0.01, "max pressure error / (ρ0 g H)"),
    "taylor_green": ("ke_decay_rate_error", 0.02, "kinetic-energy decay-rate relative error, Re = 100"),
    "poiseuille": ("profile_error_steady", 0.01, "steady profile L∞ error / u_max"),
    "mms": ("velocity_l1_error_end", 0.01, "manufactured cells, velocity L1 error at t = L/U"),
    "mms_walls": ("velocity_l1_error_end", 0.01, "manufactured channel (walls), velocity L1 error at t = L/U"),
}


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


def collect(results: dict, ladders: dict, models: tuple, command: str) -> xr.Dataset:
    """The accuracy dataset from {scene: sweep folder}: each case's own diagnostics.nc attributes.

    ladders: {scene: fluid particles per level, coarsest first}, the `level` axis; models: the
    `model` axis; command: the command line that ran the ladders (an attribute).
    """
    scenes = list(results)
    n_lev = max(len(ladders[s]) for s in scenes)
    shape = (len(scenes), len(models), n_lev)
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
            if at.get("model") not in models or n not in ladders[scene]:
                continue
            j, k = models.index(at["model"]), ladders[scene].index(n)
            status[i, j, k] = str(at.get("status", "failed"))
            fields["error"][i, j, k] = float(at.get(TARGETS[scene][0], math.nan))
            fields["spacing"][i, j, k] = float(at.get("info_dx", math.nan))
            fields["n_fluid"][i, j, k] = float(at.get("info_n_fluid", math.nan))
            fields["wall_time"][i, j, k] = float(at.get("wall_s", math.nan))
            fields["steps"][i, j, k] = float(at.get("steps", math.nan))
            fields["particle_steps"][i, j, k] = float(at.get("particle_steps", math.nan))
        for j in range(len(models)):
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
        coords={"scene": scenes, "model": list(models), "level": np.arange(n_lev)},
        attrs={"title": "sphsweep accuracy ladders", "created": time.strftime("%Y-%m-%d %H:%M:%S"),
               "command": command},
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
