"""Work-precision summarised: one row per case of the sweep (error against stepping wall time),
the Pareto front per scene, the scaling run and the naive O(N²) yardstick as one dataset, and the
markdown tables of docs/work-precision.md. The cases, the scaling run and the naive loop are run by
bench/work_precision.py."""

import json
import math
import os
import time
from pathlib import Path

import numpy as np
import xarray as xr

from ..core.models import get_model
from ..io.dataset import find_cases
from .accuracy import TARGETS

# The dataset's order along scene and solver (conf/experiment/work_precision.yaml's sweep).
SCENES = ("martin_moyce", "taylor_green", "hydrostatic")
SOLVERS = ("wcsph", "wcsph_divergence", "wcsph_standard", "wcsph_safety05", "wcsph_safety2", "wcsph_spiky",
           "wcsph_muller_pressure", "wcsph_leapfrog", "wcsph_symplectic", "wcsph_h25", "wcsph_noshift", "wcsph_laplacian",
           "wcsph_corrected", "paper", "paper_safety05", "paper_report3d")


def collect_cases(sweep: Path) -> list[dict]:
    """One dict per case of the sweep, from each case's own diagnostics.nc attributes: scene,
    solver, model, n_particles, status, error (the scene's TARGETS measure), wall_s (stepping, s),
    compile_s (s), steps, particle_steps, n_fluid, spacing (m)."""
    rows = []
    for path in find_cases(sweep):
        with xr.open_dataset(path, engine="netcdf4") as f:
            at = dict(f.attrs)
        c = json.loads(at["sweep_coords"])
        scene = at["scenario"]
        rows.append(dict(scene=scene, solver=str(c.get("solver", at["model"])), model=at["model"],
                         n_particles=int(c.get("scenario_n_particles", 0)), status=at["status"],
                         error=float(at.get(TARGETS[scene][0], math.nan)) if scene in TARGETS else math.nan,
                         wall_s=float(at["stepping_wall_s"]), compile_s=float(at.get("compile_s", math.nan)),
                         steps=int(at["steps"]), particle_steps=int(at["particle_steps"]),
                         n_fluid=int(at.get("info_n_fluid", 0)), spacing=float(at.get("info_dx", math.nan))))
    return rows


def naive_rate_at(naive: list[dict], n: float) -> float:
    """The naive loop's particle-steps/s at n particles: c / n fitted to the measured sizes (O(N²))."""
    if not naive:
        return math.nan
    c = np.median([r["particle_steps_per_s"] * r["n_fluid"] for r in naive])
    return float(c / n)


def pareto(points: list[tuple[float, float]]) -> list[int]:
    """Indices of the points (wall, error) that no other point beats in both (lower is better)."""
    keep = []
    for i, (w, e) in enumerate(points):
        if not (math.isfinite(w) and math.isfinite(e)):
            continue
        if not any((w2 <= w and e2 <= e) and (w2 < w or e2 < e)
                   for j, (w2, e2) in enumerate(points) if j != i and math.isfinite(w2) and math.isfinite(e2)):
            keep.append(i)
    return sorted(keep, key=lambda i: points[i][0])


def dominance(rows: list[dict], scene: str) -> tuple[int, int]:
    """(paper points dominated by some wcsph point, paper points) for one scene."""
    pts = [r for r in rows if r["scene"] == scene and math.isfinite(r["error"]) and r["status"] == "completed"]
    paper = [r for r in pts if r["model"] == "paper"]
    wc = [r for r in pts if r["model"] == "wcsph"]
    dom = sum(any(w["wall_s"] <= p["wall_s"] and w["error"] <= p["error"] for w in wc) for p in paper)
    return dom, len(paper)


def to_dataset(rows, scaling, naive, command: str) -> xr.Dataset:
    """The work-precision dataset over (scene, solver, level) from collect_cases' rows, with the
    scaling run over `size` and the naive loop over `naive_size` (each a list of dicts, or empty)."""
    scenes = sorted({r["scene"] for r in rows}, key=lambda s: SCENES.index(s) if s in SCENES else 99)
    solvers = [s for s in SOLVERS if any(r["solver"] == s for r in rows)] + \
        sorted({r["solver"] for r in rows} - set(SOLVERS))
    levels = sorted({r["n_particles"] for r in rows})
    shape = (len(scenes), len(solvers), len(levels))
    names = ("error", "wall_s", "compile_s", "steps", "particle_steps", "n_fluid", "spacing")
    data = {k: np.full(shape, np.nan) for k in names}
    status = np.full(shape, "", dtype=object)
    front = np.zeros(shape, dtype=np.int8)
    for r in rows:
        i, j, k = scenes.index(r["scene"]), solvers.index(r["solver"]), levels.index(r["n_particles"])
        for key in names:
            data[key][i, j, k] = r[key]
        status[i, j, k] = r["status"]
    for i, sc in enumerate(scenes):
        idx = [(j, k) for j in range(len(solvers)) for k in range(len(levels))
               if status[i, j, k] == "completed"]
        pts = [(data["wall_s"][i, j, k], data["error"][i, j, k]) for j, k in idx]
        for p in pareto(pts):
            front[i][idx[p]] = 1
    rate = data["particle_steps"] / data["wall_s"]
    naive_ref = np.vectorize(lambda n: naive_rate_at(naive, n))(data["n_fluid"])
    dims = ("scene", "solver", "level")
    ds = xr.Dataset(
        {
            "error": (dims, data["error"], {"long_name": "the scene's accuracy measure (accuracy.TARGETS)"}),
            "wall_time": (dims, data["wall_s"], {"long_name": "stepping wall time (compile apart)", "units": "s"}),
            "compile_time": (dims, data["compile_s"], {"units": "s"}),
            "steps": (dims, data["steps"]),
            "particle_steps": (dims, data["particle_steps"]),
            "particle_steps_per_s": (dims, rate),
            "speedup_vs_naive": (dims, rate / naive_ref, {"long_name": "particle-steps/s over the naive O(N^2) loop's at the same N (c/N fit)"}),
            "n_fluid": (dims, data["n_fluid"]),
            "spacing": (dims, data["spacing"], {"units": "m"}),
            "status": (dims, status.astype(str)),
            "pareto": (dims, front, {"long_name": "1 on the scene's Pareto front of (wall time, error)"}),
            "target": (("scene",), np.array([TARGETS[s][1] for s in scenes])),
            "target_name": (("scene",), np.array([TARGETS[s][0] for s in scenes])),
        },
        coords={"scene": scenes, "solver": solvers, "level": levels},
        attrs={"title": "sphsweep work-precision benchmark", "command": command,
               "created": time.strftime("%Y-%m-%d %H:%M:%S"), "cpus": os.cpu_count(),
               "float32": "not offered: the core computes in float64 only"},
    )
    if scaling:
        ds = ds.assign_coords(size=[r["n_fluid"] for r in scaling])
        for key in ("n_total", "ns_per_particle_step", "particle_steps_per_s", "bytes_per_particle",
                    "mean_neighbours", "wall_s", "steps"):
            ds[f"scaling_{key}"] = ("size", np.array([r[key] for r in scaling], dtype=float))
        ds["scaling_speedup_vs_naive"] = ("size", np.array(
            [r["particle_steps_per_s"] / naive_rate_at(naive, r["n_fluid"]) for r in scaling]))
    if naive:
        ds = ds.assign_coords(naive_size=[r["n_fluid"] for r in naive])
        ds["naive_particle_steps_per_s"] = ("naive_size", np.array([r["particle_steps_per_s"] for r in naive]))
        ds["naive_wall_s"] = ("naive_size", np.array([r["wall_s"] for r in naive]))
    return ds


def default_axes() -> tuple:
    """The wcsph defaults (labelled with the preset's own values, core/models.py) and the variants
    of the sweep that change one of them (conf/solver/)."""
    m = get_model("wcsph")
    shifting = "off" if m.shifting == 0 else f"A = {m.shifting:g}"
    delta = ("gradient form" if m.delta_gradient else
             "less the hydrostatic part" if m.delta_hydrostatic else "Molteni & Colagrossi's")
    return (
        (f"step: safety {m.safety:g} (CFL number {m.cfl:g})", ("wcsph_safety05", "wcsph_safety2")),
        (f"integrator: {m.integrator}", ("wcsph_leapfrog", "wcsph_symplectic")),
        (f"h/dx: {m.h_over_dx:g}", ("wcsph_h25",)),
        (f"operators: {m.operators}, δ-SPH: {delta}, artificial viscosity: {m.av_switch}",
         ("wcsph_divergence", "wcsph_standard", "wcsph_laplacian", "wcsph_corrected")),
        (f"shifting: {shifting}", ("wcsph_noshift",)),
    )


def defaults_table(ds) -> str:
    """Each wcsph default against the variants that change it, per scene: error and stepping wall
    time of the variant over the default's at each level, and how many of the default's points a
    variant's point dominates (as cheap or cheaper and as accurate or more, one of them strictly).
    Markdown; empty if the sweep has no `wcsph` runs."""
    if "wcsph" not in ds["solver"].values:
        return ""
    out = ["| default | variant | scene | error, variant / default (by level) | wall, variant / "
           "default | default points dominated | default points on the front |",
           "|---|---|---|---|---|---:|---:|"]

    def points(c, sv):
        ok = c["status"].sel(solver=sv) == "completed"
        return [(float(w), float(e)) for w, e, o in zip(c["wall_time"].sel(solver=sv).values,
                                                          c["error"].sel(solver=sv).values, ok.values)
                if o and math.isfinite(float(e))]

    for axis, variants in default_axes():
        for sv in variants:
            if sv not in ds["solver"].values:
                continue
            for sc in ds["scene"].values:
                c = ds.sel(scene=sc)
                base, alt = c.sel(solver="wcsph"), c.sel(solver=sv)
                er = [f"{float(a) / float(b):.2f}" if str(sa) == "completed" and str(sb) == "completed"
                      and float(b) > 0 else (str(sa) or "–")
                      for a, b, sa, sb in zip(alt["error"].values, base["error"].values,
                                              alt["status"].values, base["status"].values)]
                wr = [f"{float(a) / float(b):.2f}" if float(b) > 0 and math.isfinite(float(a)) else "–"
                      for a, b in zip(alt["wall_time"].values, base["wall_time"].values)]
                dp = points(c, "wcsph")
                ap = points(c, sv)
                dom = sum(any(w2 <= w and e2 <= e and (w2 < w or e2 < e) for w2, e2 in ap) for w, e in dp)
                front = int(c["pareto"].sel(solver="wcsph").sum())
                out.append(f"| {axis} | {sv} | {sc} | {' / '.join(er)} | {' / '.join(wr)} | "
                           f"{dom} of {len(dp)} | {front} of {len(dp)} |")
    return "\n".join(out)


def table(ds, rows) -> str:
    """The markdown tables of docs/work-precision.md: every run, the cheapest configuration meeting each
    scene's target, and the scaling run."""
    out = ["| scene | solver | particles | error | wall (s) | particle-steps/s | × naive | steps | Pareto |",
           "|---|---|---:|---:|---:|---:|---:|---:|:-:|"]
    for sc in ds["scene"].values:
        c = ds.sel(scene=sc)
        for sv in c["solver"].values:
            for lv in c["level"].values:
                d = c.sel(solver=sv, level=lv)
                if not str(d["status"].values):
                    continue
                st = str(d["status"].values)
                e = float(d["error"])
                out.append(f"| {sc} | {sv} | {int(d['n_fluid']):,} | "
                           f"{'%.3g' % e if st == 'completed' else st} | {float(d['wall_time']):.2f} | "
                           f"{float(d['particle_steps_per_s']):.3g} | {float(d['speedup_vs_naive']):.3g} | "
                           f"{int(d['steps'])} | {'●' if int(d['pareto']) else ''} |")
    out += ["", "| scene | target | cheapest configuration meeting it | wall (s) | most accurate | "
            "paper points dominated by a wcsph point |", "|---|---|---|---:|---|---|"]
    for sc in ds["scene"].values:
        c = ds.sel(scene=sc)
        tgt = float(c["target"])
        ok = (c["status"] == "completed") & (c["error"] <= tgt)
        if bool(ok.any()):
            w = c["wall_time"].where(ok)
            j, k = np.unravel_index(int(np.nanargmin(w.values)), w.shape)
            cheap = f"{c['solver'].values[j]} at {int(c['n_fluid'].values[j, k]):,} particles " \
                    f"(error {float(c['error'].values[j, k]):.3g})"
            cheap_w = f"{float(w.values[j, k]):.2f}"
        else:
            cheap, cheap_w = "none in this sweep", ""
        e = c["error"].where(c["status"] == "completed")
        j, k = np.unravel_index(int(np.nanargmin(e.values)), e.shape)
        best = f"{c['solver'].values[j]} at {int(c['n_fluid'].values[j, k]):,} ({float(e.values[j, k]):.3g})"
        dom, tot = dominance(rows, str(sc))
        out.append(f"| {sc} | {str(c['target_name'].values)} ≤ {tgt:g} | {cheap} | {cheap_w} | {best} | {dom} of {tot} |")
    defaults = defaults_table(ds)
    if defaults:
        out += ["", defaults]
    if "size" in ds.coords:
        out += ["", "| fluid particles | total (with walls) | ns / particle-step | particle-steps/s | × naive | peak B / particle |",
                "|---:|---:|---:|---:|---:|---:|"]
        for i in range(ds.sizes["size"]):
            out.append(f"| {int(ds['size'].values[i]):,} | {int(ds['scaling_n_total'].values[i]):,} | "
                       f"{float(ds['scaling_ns_per_particle_step'].values[i]):.0f} | "
                       f"{float(ds['scaling_particle_steps_per_s'].values[i]):.3g} | "
                       f"{float(ds['scaling_speedup_vs_naive'].values[i]):.3g} | "
                       f"{float(ds['scaling_bytes_per_particle'].values[i]):.0f} |")
    if "naive_size" in ds.coords:
        out += ["", "naive O(N²) numpy loop (particle-steps/s): " + ", ".join(
            f"N = {int(n):,}: {float(r):.3g}" for n, r in zip(ds["naive_size"].values,
                                                               ds["naive_particle_steps_per_s"].values))]
    return "\n".join(out)
