"""Every figure of sphsweep, drawn with matplotlib (Agg, no display) into PNG files: a gathered
sweep's comparison figures (the Fig. 1 grid of snapshots, kinetic energy, density error, the dam's
front, one per validation scene against its reference), the stability map's heat maps and the
work-precision benchmark's error against wall time and its scaling. Axes carry units (SI for the
wcsph model; the paper model's Table 1 numbers are in units the report never names, and are called
model units), legends say each case in words (μ = 0.25 Pa·s), and a sweep gets the figures of
what it ran only."""

import itertools
import math
import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from ..scenes.martin_moyce import reference as martin_moyce  # noqa: E402
from ..scenes.poiseuille import STARTUP_TIMES  # noqa: E402
from .stability_maps import CLASSES, SHORT_REASONS, step_axis  # noqa: E402


# --------------------------------------------------------------------------------------------
# A gathered sweep
# --------------------------------------------------------------------------------------------

FIG1_SCENES = ("dam", "single_stream", "multi_stream")  # the report's row order: a–b, c–d, e–f
MAX_GRIDS = 4  # snapshot grids a sweep gets at most (one per model beyond; see snapshot_figures)
MAX_LINES = 12  # cases a time panel tells apart one by one; beyond, lines by viscosity only
SCENE_NAMES = {"dam": "dam break", "single_stream": "single stream", "multi_stream": "multi stream",
               "martin_moyce": "Martin & Moyce dam break", "hydrostatic": "hydrostatic tank",
               "taylor_green": "Taylor–Green vortex", "poiseuille": "Poiseuille flow",
               "mms": "manufactured solution"}
SI = dict(length="m", speed="m/s", energy="J/m", viscosity="Pa·s", time="s")
# paper keeps the report's Table 1 numbers (width 5, ρ0 = 1, g = 9.81/1000) in units the report
# never names; its times are seconds like every model's (core/models.py).
MODEL_UNITS = {"wcsph": SI}
OTHER_UNITS = dict(length="model length unit", speed="model speed unit", energy="model energy unit",
                   viscosity="model viscosity unit", time="s")
NOZZLES = {"not yet open": "white", "pouring": "0.15", "spent": "0.7"}  # nozzle state: face colour


def _nozzle_states(case, t: float) -> list[tuple]:
    """(x, y, width, state) of each nozzle of a case at time t (s), state a key of NOZZLES: not yet
    open, pouring, or spent once it has poured its last row; [] for a case without nozzles (the
    dam) or from a sweep that did not record them. Positions in m."""
    if "nozzle_x" not in case:
        return []
    stop = case["nozzle_stop"].values if "nozzle_stop" in case else np.full(case.sizes["nozzle"], np.nan)
    out = []
    for nx, ny, nw, t0, t1 in zip(*(case[f"nozzle_{q}"].values for q in ("x", "y", "width", "start")), stop):
        if not np.isfinite(nx):
            continue
        state = ("not yet open" if t < t0 - 1e-9 else
                 "spent" if np.isfinite(t1) and t > t1 + 1e-9 else "pouring")
        out.append((float(nx), float(ny), float(nw), state))
    return out


def _save(fig, path: Path, dpi: int) -> Path:
    """Write the figure and free it (tests replace this to look at the figure itself)."""
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def _units(models) -> dict:
    """Unit names for the quantities drawn from cases of `models` (one name a quantity, or the
    per-model names joined when the models differ)."""
    per = {str(m): MODEL_UNITS.get(str(m), OTHER_UNITS) for m in models} or {"wcsph": SI}
    if len({tuple(u.items()) for u in per.values()}) == 1:
        return next(iter(per.values()))
    return {k: "; ".join(f"{u[k]} ({m})" for m, u in per.items()) for k in SI}


def _models(sweep) -> list:
    return [str(m) for m in np.atleast_1d(sweep["model"].values)] if "model" in sweep.coords else ["wcsph"]


def _num(v) -> str:
    """A value in 3 significant digits, powers of ten written out beyond 10⁻³ … 10⁴ (3.54 × 10⁻⁷)."""
    v = float(v)
    if v == 0 or not math.isfinite(v) or 1e-3 <= abs(v) < 1e4:
        return f"{v:.3g}"
    e = int(math.floor(math.log10(abs(v))))
    m = v / 10.0**e
    sup = str(e).translate(str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹"))
    return ("" if f"{m:.3g}" == "1" else f"{m:.3g} × ") + f"10{sup}"


def _value_label(dim: str, v, model: str = "wcsph") -> str:
    """One swept value in words: μ = 0.25 Pa·s, N = 1600 particles, model paper, safety factor 0.5."""
    if dim == "viscosity":
        return f"μ = {_num(v)} {_units([model])['viscosity']}"
    if dim == "model":
        return f"model {v}"
    if dim in ("scenario_n_particles", "n_particles"):
        return f"N = {int(v)} particles"
    if dim == "model_dt":
        return f"Δt = {_num(v)} s"
    if dim == "model_safety":
        return f"safety factor {_num(v)}"
    name = dim.removeprefix("scenario_").removeprefix("model_").replace("_", " ")
    return f"{name} = {_num(v) if isinstance(v, (float, np.floating)) else v}"


def _case_label(sel: dict, sweep, skip=("scenario",)) -> str:
    """A case in words: its viscosity, and each other swept value that varies in the sweep."""
    model = str(sel.get("model", _models(sweep)[0]))
    parts = []
    for d, v in sel.items():
        if d in skip or (d != "viscosity" and sweep.sizes.get(d, 1) < 2):
            continue
        parts.append(_value_label(d, v, model))
    return ", ".join(parts)


def _cases(sweep):
    """(selection, one case's dataset) for every case that ran (status not empty), the selection
    naming every dimension of `status` (scenario, viscosity, model and any swept key)."""
    dims = list(sweep["status"].dims)
    stacked = sweep["status"].stack(case=dims)
    for idx in range(stacked.sizes["case"]):
        sel = {d: stacked["case"].values[idx][i] for i, d in enumerate(dims)}
        if str(sweep["status"].sel(sel).values):
            yield sel, sweep.sel(sel)


def _scene_order(scenes) -> list[str]:
    """The Fig. 1 scenes in the report's order, then the others alphabetically."""
    scenes = [str(s) for s in scenes]
    return [s for s in FIG1_SCENES if s in scenes] + sorted(s for s in scenes if s not in FIG1_SCENES)


def _styles(sels: list[dict], sweep) -> list[dict]:
    """Line styles, one per case: the colour follows the viscosity (the same in every figure), the
    line style the other swept values, or the viscosity too when nothing else varies, so that the
    lines stay apart in greyscale."""
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    dashes = ["-", "--", ":", "-."]
    def rest_of(sel):  # the other swept values, numbers as numbers (N = 312 before N = 1250)
        return tuple((k, (0, float(v), "") if isinstance(v, (int, float, np.number)) else (1, 0.0, str(v)))
                     for k, v in sel.items() if k not in ("scenario", "viscosity"))

    visc = sorted({float(s["viscosity"]) for s in sels})
    rest = sorted({rest_of(s) for s in sels})
    out = []
    for s in sels:
        ci = visc.index(float(s["viscosity"]))
        ri = rest.index(rest_of(s))
        li = ri if len(rest) > 1 else ci
        out.append(dict(color=colours[ci % len(colours)], ls=dashes[li % len(dashes)],
                        marker=[None, "o", "s", "^"][(li // len(dashes)) % 4], markevery=0.1, ms=3))
    return out


def _ended(case) -> str:
    """' (diverged)' or ' (failed)' for a case that did not complete, else ''."""
    st = str(case["status"].values)
    return "" if st in ("completed", "") else f" ({st})"


def _ran(sweep, scene: str) -> list[tuple[dict, object]]:
    """(selection, case) for every case of `scene` that ran, in the sweep's order."""
    if scene not in [str(s) for s in sweep["scenario"].values]:
        return []
    return [(sel, case) for sel, case in _cases(sweep.sel(scenario=[scene]))]


def _one_legend(fig, axes, fontsize=9) -> int:
    """One legend below the panels when every panel draws the same cases, else one a panel.
    Returns the rows of the legend below (0: none there)."""
    labels = [tuple(ax.get_legend_handles_labels()[1]) for ax in axes]
    if labels and len(set(labels)) == 1 and labels[0]:
        h, lb = axes[0].get_legend_handles_labels()
        # As many columns as the figure's width holds (a wider legend is cut off at its edges).
        per = max(len(t) for t in lb) * fontsize * 0.55 / 72 + 0.6  # in per entry, about
        ncols = max(1, min(len(lb), 4, int(fig.get_figwidth() / per)))
        fig.legend(h, lb, loc="lower center", bbox_to_anchor=(0.5, 0.0), ncols=ncols,
                   fontsize=fontsize, frameon=False)
        return -(-len(lb) // ncols)
    for ax in axes:
        if ax.get_legend_handles_labels()[1]:
            ax.legend(fontsize=fontsize - 1)
    return 0


def _snapshot_indices(case, n: int) -> np.ndarray:
    """Up to n of a case's snapshots with data, evenly over the run (all of them when fewer)."""
    if "particle_x" not in case:
        return np.array([], dtype=int)
    has = np.isfinite(case["particle_x"].values).any(axis=-1)
    avail = case["snapshot"].values[has]
    if len(avail) <= n:
        return avail
    return avail[np.unique(np.round(np.linspace(0, len(avail) - 1, n)).astype(int))]


def snapshot_figures(sweep, folder: Path, max_times: int = 4) -> list[Path]:
    """The Fig. 1 grid of particle snapshots coloured by speed: a row per scene in the report's
    order (dam, single stream, multi stream), a column per viscosity, and in each case up to
    `max_times` snapshots over its run side by side; nozzles drawn (filled once open).

    Only what the sweep ran is drawn: the rows of the Fig. 1 scenes it has, the viscosities any of
    them ran at. With all three scenes the file is `fig1_snapshots.png`; with fewer (a dam-only
    sweep) it is `snapshots.png`, holding only its rows (it is not the report's Fig. 1). A sweep over
    models or other keys gives one file per combination (`fig1_snapshots_model=paper.png`) up to
    MAX_GRIDS of them; a larger one (the stability map's 24) one file per model at the first value
    of each other swept key, its title naming them (the rest are in sweep.nc).
    Returns the files written ([] when the sweep has no Fig. 1 scene with snapshots).
    """
    folder = Path(folder)
    if "particle_x" not in sweep:
        return []
    scen = [s for s in FIG1_SCENES if any(_snapshot_indices(c, 1).size for _, c in _ran(sweep, s))]
    if not scen:
        return []
    other = [d for d in sweep["status"].dims if d not in ("scenario", "viscosity")]
    stem = "fig1_snapshots" if len(scen) == len(FIG1_SCENES) else "snapshots"
    combos = [dict(zip(other, values)) for values in itertools.product(*[sweep[d].values for d in other])]
    reduced = len(combos) > MAX_GRIDS
    if reduced:
        combos = [c for c in combos if all(c[d] == sweep[d].values[0] for d in other if d != "model")]
    made = []
    for combo in combos:
        sub = sweep.sel(combo)
        rows = [s for s in scen if any(_snapshot_indices(c, 1).size for _, c in _ran(sub, s))]
        if not rows:
            continue
        suffix = "".join(f"_{d}={_fmt(combo[d])}" for d in other
                         if len({c[d] for c in combos}) > 1)
        made.append(_snapshot_grid(sub, rows, folder / f"{stem}{suffix}.png", combo, sweep,
                                   stem == "fig1_snapshots", max_times, reduced))
    return made


def _snapshot_grid(sub, rows: list[str], path: Path, combo: dict, sweep, full: bool,
                   max_times: int, reduced: bool = False) -> Path:
    """One snapshot grid (see snapshot_figures) of `sub`, the sweep at one value of every
    dimension but scenario and viscosity (`combo`); reduced: the sweep's other values are not
    drawn (the title says so)."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    from matplotlib.patches import Rectangle

    model = str(combo.get("model", _models(sub)[0]))
    u = _units([model])
    status = sub["status"].sel(scenario=rows)
    visc = [v for v in sub["viscosity"].values if (status.sel(viscosity=v).astype(str) != "").any()]
    cells = {(s, v): sub.sel(scenario=s, viscosity=v) for s in rows for v in visc}
    n_t = max(_snapshot_indices(c, max_times).size for c in cells.values())
    drawn = sub.sel(scenario=rows, viscosity=visc)
    xs, ys, sp = (drawn[k].values for k in ("particle_x", "particle_y", "particle_speed"))
    dx = drawn["spacing"].values if "spacing" in drawn else np.zeros(1)
    dx = float(np.nanmax(dx)) if np.isfinite(dx).any() else 0.0  # m
    width = drawn["tank_width"].values if "tank_width" in drawn else np.full(1, np.nan)  # m
    # A sweep from before tank_width was gathered: fluid particles sit half a spacing from the walls.
    width = float(np.nanmax(width)) if np.isfinite(width).any() else float(np.nanmax(xs)) + 0.5 * dx
    nozzle_top = [0.0]
    if "nozzle_y" in drawn:
        nozzle_top.append(float(np.nanmax(drawn["nozzle_y"].values, initial=0.0)) + 0.06 * width)
    # The height shown: the fluid and the nozzles; the few splash particles above are counted.
    top = 1.08 * max(float(np.nanpercentile(ys, 99.8)), *nozzle_top)
    vmax = float(np.nanpercentile(sp, 99)) or 1.0  # a few splash particles would wash the colours out
    norm = Normalize(0.0, vmax)
    # Panel width (in): a case's panels together leave room for its heading (one snapshot a case:
    # wider panels).
    panel_w = max(1.45, 3.4 / n_t)
    panel_h = panel_w * top / width
    # One grid: n_t columns a viscosity, a narrow empty column between viscosities. Its margins
    # are fixed in inches (tick labels, the headings above each row, the colour bar, the nozzle
    # key), not found by matplotlib's constrained layout, which measured every panel's ticks and
    # took ~1.5 s of a `make fig1` of ~11 s (cProfile); the panels' content is always the same.
    ncol = len(visc) * n_t + len(visc) - 1
    ratios = ([1.0] * n_t + [0.12]) * (len(visc) - 1) + [1.0] * n_t
    gap = 0.06  # between a case's panels, a fraction of a panel's width
    left, right, top_in, bottom = 0.6, 1.0, 0.75, 0.5 + 0.22  # in; bottom: x labels and the key
    head = 0.45  # in above each row: its case heading and its panels' times
    width_in = panel_w * (sum(ratios) + gap * (ncol - 1))
    fig_w = left + width_in + right
    fig_h = top_in + len(rows) * panel_h + (len(rows) - 1) * head + bottom
    fig, grid = plt.subplots(len(rows), ncol, squeeze=False, sharex=True, sharey=True,
                             figsize=(fig_w, fig_h),
                             gridspec_kw=dict(width_ratios=ratios, left=left / fig_w,
                                              right=1.0 - right / fig_w, bottom=bottom / fig_h,
                                              top=1.0 - top_in / fig_h,
                                              wspace=gap * ncol / sum(ratios), hspace=head / panel_h))
    for j in range(1, len(visc)):
        for ax in grid[:, j * (n_t + 1) - 1]:
            ax.set_visible(False)
    # Marker area (pt²) of about one spacing at this panel width: the fluid reads as a continuum.
    size = max(0.5, (0.9 * dx / width * panel_w * 72.0) ** 2) if dx > 0 else 2.0
    letters = iter("abcdefghijklmnopqrstuvwxyz")
    states = set()  # the nozzle states drawn, for the key
    for i, s in enumerate(rows):
        for j, v in enumerate(visc):
            case = cells[(s, v)]
            st = str(case["status"].values)
            note = "" if st == "completed" else (" (not run)" if not st else f" ({st})")
            axs = grid[i, j * (n_t + 1): j * (n_t + 1) + n_t]
            # The case's heading sits in the empty first line of its panels' titles (kept out of
            # the layout: counted in, its width would widen the first panel's column).
            heading = axs[0].annotate(f"({next(letters)}) {SCENE_NAMES.get(s, s)}, "
                                   f"{_value_label('viscosity', v, model)}{note}", (0.0, 1.0),
                                   xycoords="axes fraction", xytext=(0.0, 13.0), textcoords="offset points",
                                   ha="left", va="bottom", fontsize=9, fontweight="bold")
            heading.set_in_layout(False)
            ks = _snapshot_indices(case, max_times)
            for k_i, ax in enumerate(axs):
                ax.set_xlim(0.0, width)
                ax.set_ylim(0.0, top)
                ax.set_aspect("equal")
                ax.tick_params(labelsize=7)
                if k_i == 0:
                    ax.set_ylabel(f"y ({u['length']})", fontsize=8)
                if i == len(rows) - 1:
                    ax.set_xlabel(f"x ({u['length']})", fontsize=8)
                if k_i >= ks.size:
                    ax.text(0.5, 0.5, "no snapshot" if st else "not run", ha="center", va="center",
                            fontsize=7, transform=ax.transAxes)
                    continue
                k = ks[k_i]
                t = float(case["snapshot_time"].sel(snapshot=k).values)
                x = case["particle_x"].sel(snapshot=k).values
                y = case["particle_y"].sel(snapshot=k).values
                c = case["particle_speed"].sel(snapshot=k).values
                ok = np.isfinite(x) & np.isfinite(y)
                ax.scatter(x[ok], y[ok], c=c[ok], s=size, cmap="viridis", norm=norm, linewidths=0)
                ax.set_title(f"\nt = {t:.2f} {u['time']}", fontsize=8, pad=2)
                above = int((y[ok] > top).sum())
                if above:
                    ax.text(0.98, 0.97, f"{above} above ↑", ha="right", va="top", fontsize=6,
                            transform=ax.transAxes)
                for nx, ny, nw, state in _nozzle_states(case, t):
                    # The nozzle's body above its outlet (the row of emitted particles starts at y).
                    ax.add_patch(Rectangle((nx - 0.5 * nw - 0.5 * dx, ny), nw + dx, 0.05 * width,
                                           fc=NOZZLES[state], ec=NOZZLES["pouring"], lw=0.8, zorder=3))
                    states.add(state)
    for ax in grid.flat:
        ax.label_outer()
    # No tick labels at the panel edges: "1.0" of one panel would run into "0.0" of the next.
    grid[0, 0].xaxis.set_major_locator(MaxNLocator(nbins=4, prune="both"))
    # extend: the scale stops at the 99th percentile; the few faster particles share its top colour.
    span = fig_h - top_in - bottom
    bar_h = min(0.8, 3.0 / len(rows) + 0.3) * span
    cax = fig.add_axes([(left + width_in + 0.15) / fig_w, (bottom + 0.5 * (span - bar_h)) / fig_h,
                        0.14 / fig_w, bar_h / fig_h], label="<colorbar>")  # matplotlib's own name
    fig.colorbar(ScalarMappable(norm, "viridis"), cax=cax, extend="max", label=f"speed ({u['speed']})")
    if states:
        fig.legend(handles=[Patch(fc=fc, ec=NOZZLES["pouring"], label=f"nozzle {state}")
                            for state, fc in NOZZLES.items() if state in states],
                   loc="lower center", bbox_to_anchor=(0.5, 0.0), ncols=3, fontsize=8, frameon=False)
    what = ", ".join(_value_label(d, combo[d], model) for d in combo if sweep.sizes[d] > 1)
    title = "Fig. 1" if full else "Snapshots"
    if reduced:
        what += "; the sweep's other values are in sweep.nc"
    fig.suptitle(f"{title}: particles coloured by speed" + (f" ({what})" if what else ""), fontsize=10,
                 y=1.0 - 0.08 / fig_h, va="top")
    return _save(fig, path, 150)


def _time_panels(sweep, variables: list[tuple], path: Path, panel=(3.6, 2.6)) -> Path | None:
    """A panel per (variable, scene): rows the variables, columns the scenes (the report's order),
    a line per case against time. variables: (name, y label, log y, factor to apply)."""
    scenes = [s for s in _scene_order(sweep["scenario"].values) if _ran(sweep, s)]
    variables = [v for v in variables if v[0] in sweep]
    if not scenes or not variables:
        return None
    units = _units(_models(sweep))
    # The panels' width and height (in) with the margins below; the height grows by the legend's
    # rows once they are known (the legend's columns need the final width).
    w, h = panel[0] * len(scenes) + 1.3, panel[1] * len(variables) + 0.3
    fig, axes = plt.subplots(len(variables), len(scenes), squeeze=False, sharex="col", sharey="row",
                             figsize=(w, h))
    many_lines = False
    for j, s in enumerate(scenes):
        ran = _ran(sweep, s)
        styles = _styles([sel for sel, _ in ran], sweep)
        labels = [_case_label(sel, sweep) + _ended(case) for sel, case in ran]
        if len(ran) > MAX_LINES:
            # A map's dozens of cases: thin lines coloured by viscosity (dashed by model when
            # there are several), one legend entry each.
            keep = ("scenario", "viscosity", "model")
            only = [{k: v for k, v in sel.items() if k in keep} for sel, _ in ran]
            styles = [dict(st, marker=None, lw=0.6, alpha=0.6) for st in _styles(only, sweep)]
            if len(_models(sweep)) < 2:
                styles = [dict(st, ls="-") for st in styles]
            labels = [_case_label(sel, sweep) for sel in only]
            labels = [lb if lb not in labels[:k] else None for k, lb in enumerate(labels)]
        for i, (name, ylabel, log, factor) in enumerate(variables):
            ax = axes[i, j]
            for (sel, case), style, label in zip(ran, styles, labels):
                y = case[name].dropna("time")
                if y.size == 0:
                    continue
                vals = y.values * factor
                if log:
                    vals = np.where(vals > 0, vals, np.nan)
                ax.plot(y["time"].values, vals, label=label, **{"lw": 1.3, **style})
                if _ended(case):
                    # Where a diverged or failed run stopped (a lone last point draws no line).
                    ax.plot(y["time"].values[-1:], vals[-1:], "x", color=style["color"], ms=6)
            if log:
                ax.set_yscale("log")
            if i == 0:
                many = f"\n({len(ran)} cases, coloured by viscosity)" if len(ran) > MAX_LINES else ""
                many_lines = many_lines or bool(many)
                ax.set_title(SCENE_NAMES.get(s, s) + many, fontsize=10)
            if i == len(variables) - 1:
                ax.set_xlabel(f"time ({units['time']})")
            if j == 0:
                ax.set_ylabel(ylabel.format(**units))
            ax.grid(True, which="major", alpha=0.3)
    # Margins fixed in inches (not matplotlib's constrained layout, which measured every panel's
    # ticks: ~0.5 s a figure in `make fig1`): the two-line y labels and log ticks at the left, the
    # scenes' titles above, the x label and the legend's rows below.
    legend_rows = _one_legend(fig, list(axes[0]))
    left, top, bottom, gap = 1.0, 0.5 if many_lines else 0.35, 0.55 + 0.22 * legend_rows, 0.2
    fig.set_size_inches(w, h + top + bottom)
    fig.subplots_adjust(left=left / w, right=1.0 - 0.2 / w, top=1.0 - top / (h + top + bottom),
                        bottom=bottom / (h + top + bottom), wspace=gap / (panel[0] - gap),
                        hspace=gap / (panel[1] - gap))
    return _save(fig, path, 130)


def kinetic_energy(sweep, path: Path) -> Path | None:
    """Kinetic energy (J/m) against time (s), a panel per scene on a log axis, a line per case
    (colour: viscosity); a start from rest (zero energy) is left off the log axis. None when the
    sweep has no case."""
    return _time_panels(sweep, [("kinetic_energy", "kinetic energy ({energy})", True, 1.0)], path,
                        panel=(3.8, 3.2))


def density_error(sweep, path: Path) -> Path | None:
    """Density error against time (s), a column per scene: the largest |ρ − ρ₀|/ρ₀ over all fluid
    particles (set by spray particles with few neighbours), its 99th percentile over the bulk (the
    compression the model allows), and the share of fluid particles in spray, all in % (log axes
    for the errors). None when the sweep has no case."""
    return _time_panels(sweep, [
        ("density_error_max", "max over all particles\n|ρ − ρ₀| / ρ₀ (%)", True, 100.0),
        ("density_error_bulk_p99", "99th percentile in the bulk\n|ρ − ρ₀| / ρ₀ (%)", True, 100.0),
        ("spray_fraction", "spray\n(% of fluid particles)", False, 100.0),
    ], path)


def dam_front(sweep, path: Path) -> Path | None:
    """The dam's surge front Z/a against T = t√(2g/a), with Martin & Moyce's data."""
    ran = _ran(sweep, "dam")
    if "front_z_over_a" not in sweep or not ran:
        return None
    fig, ax = plt.subplots(figsize=(6, 4), layout="constrained")
    data = martin_moyce()
    ax.plot(data[:, 0], data[:, 1], "ko", ms=4, label="Martin & Moyce 1952 (n² = 2)")
    for (sel, case), style in zip(ran, _styles([s for s, _ in ran], sweep)):
        ok = np.isfinite(case["front_z_over_a"].values)
        ax.plot(case["t_nondim"].values[ok], case["front_z_over_a"].values[ok],
                label=_case_label(sel, sweep), **style)
    ax.set_xlim(0, 4)
    ax.set_ylim(1, 5)
    ax.set_xlabel("T = t √(2g/a) (–)")
    ax.set_ylabel("surge front Z / a (–)")
    ax.set_title("dam break: surge front")
    ax.legend(fontsize=8)
    return _save(fig, path, 130)


def _scene_cases(sweep, scene: str):
    """(label, case dataset with the sweep's other dimensions dropped, line style) for every case
    of `scene`."""
    ran = _ran(sweep, scene)
    return [(_case_label(sel, sweep), case.squeeze(drop=True), style)
            for (sel, case), style in zip(ran, _styles([s for s, _ in ran], sweep))]


def _finish(fig, ax, path):
    ax.legend(fontsize=7)
    fig.set_layout_engine("constrained")
    return _save(fig, path, 130)


def validation_figures(sweep, folder: Path) -> list[Path]:
    """One figure per validation scene present, every case of it against the reference."""
    folder = Path(folder)
    made = []
    cases = _scene_cases(sweep, "martin_moyce")
    if cases:
        fig, ax = plt.subplots(figsize=(6, 4))
        data = martin_moyce()
        ax.plot(data[:, 0], data[:, 1], "ko", label="Martin & Moyce 1952 (n² = 2, a = 2.25 in)")
        ax.plot([0, 4.5], [1, 10], "k:", lw=0.8, label="Ritter (shallow water) 1 + 2T, a bound")
        for label, c, style in cases:
            ok = np.isfinite(c["front_z_over_a"].values)
            ax.plot(c["t_nondim"].values[ok], c["front_z_over_a"].values[ok], label=label, **style)
        ax.set(xlim=(0, 4.5), ylim=(1, 7), xlabel="T = t √(2g/a) (–)", ylabel="surge front Z / a (–)",
               title="Martin & Moyce dam break: surge front")
        made.append(_finish(fig, ax, folder / "validation_martin_moyce.png"))
    cases = _scene_cases(sweep, "hydrostatic")
    if cases:
        fig, ax = plt.subplots(figsize=(5, 4))
        depth = cases[0][1]["probe_depth"].values  # (H − y) / H at each probe
        # p = ρ0 g (H − y): in these units p / (ρ0 g H) equals depth / H, the diagonal (it was
        # drawn as 1 − depth / H, mirrored; test_plots.py::test_hydrostatic_reference_is_the_diagonal).
        # Each model's own column at rest (pressure_exact) is drawn dashed in the case's colour.
        ax.plot([0.0, 1.0], [0.0, 1.0], "k-", lw=1, label="incompressible: p = ρ₀ g (H − y)")
        markers = ["o", "s", "^", "D", "v", "P", "X"]
        columns = 0
        for n, (label, c, style) in enumerate(cases):
            p = c["pressure_probe"].dropna("time", how="all")
            if p.sizes.get("time", 0) == 0:
                continue
            # ρ0 g(t) H at the last output (the incompressible pressure over its depth / H; sweeps
            # before pressure_incompressible stored that as pressure_exact).
            last = p["time"][-1]
            water = c["pressure_incompressible"] if "pressure_incompressible" in c else c["pressure_exact"]
            ref = float(np.nanmax(water.sel(time=last).values / depth))
            if "pressure_incompressible" in c:
                ax.plot(c["pressure_exact"].sel(time=last).values / ref, depth, "--", lw=0.8,
                        color=style["color"], label="_" if columns else "the model's column at rest")
                columns += 1
            ax.plot(p.isel(time=-1).values / ref, depth, markers[n % len(markers)], ms=4, mfc="none",
                    color=style["color"], ls="", label=label)
        ax.set(xlim=(0, 1), ylim=(1, 0), xlabel="pressure p / (ρ₀ g H) (–)",
               ylabel="depth below the surface (H − y) / H (–)",
               title="hydrostatic tank: pressure at the end")
        made.append(_finish(fig, ax, folder / "validation_hydrostatic.png"))
    cases = _scene_cases(sweep, "taylor_green")
    if cases:
        fig, ax = plt.subplots(figsize=(6, 4))
        drawn = False
        for label, c, style in cases:
            ke = c["kinetic_energy"].dropna("time")
            if ke.size == 0:
                continue
            t = c["t_scaled"].sel(time=ke["time"]).values if "t_scaled" in c else ke["time"].values
            ax.semilogy(t, ke.values / ke.values[0], label=label, **style)
            if not drawn:
                exact = ke.values / ke.values[0] / (1 + c["ke_ratio_error"].sel(time=ke["time"]).values)
                ax.semilogy(t, exact, "k--", label="exact: exp(−16π² t / Re)")
                drawn = True
        ax.set(xlabel="time t U / L (–)", ylabel="kinetic energy KE / KE(0) (–)",
               title="Taylor–Green vortex: kinetic energy",
               ylim=(1e-3, 1.2))
        made.append(_finish(fig, ax, folder / "validation_taylor_green.png"))
    cases = _scene_cases(sweep, "poiseuille")
    if cases:
        fig, ax = plt.subplots(figsize=(6.5, 4.5))
        y = cases[0][1]["profile_y"].values
        colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
        off = []
        drawn = False
        for n, (label, c, _) in enumerate(cases):
            prof = c["velocity_profile"].dropna("time", how="all")
            if prof.sizes.get("time", 0) == 0:
                continue
            ts = (c["t_scaled"].sel(time=prof["time"]).values if "t_scaled" in c
                  else prof["time"].values / float(prof["time"].values[-1]))
            umax = np.nanmax(c["velocity_profile_exact"].sel(time=prof["time"]).isel(time=-1).values)
            if np.nanmax(prof.values) > 1.3 * umax:
                off.append(label)
                continue
            for frac in tuple(STARTUP_TIMES) + (ts[-1],):
                k = int(np.argmin(np.abs(ts - frac)))
                ex = c["velocity_profile_exact"].sel(time=prof["time"]).isel(time=k).values
                if not drawn:
                    ax.plot(ex / umax, y, "k-", lw=0.8)
                ax.plot(prof.isel(time=k).values / umax, y, "o", ms=3, color=colours[n % len(colours)],
                        label=label if frac == ts[-1] else None)
            drawn = True
        ax.plot([], [], "k-", label="start-up series at t ν/L² = 0.02, 0.05, 0.1, 0.2 and the end")
        title = "Poiseuille flow: velocity profiles"
        if off:
            # Wrapped to the axes' width: a sweep's labels are long and would run off the figure.
            title += "\n" + textwrap.fill(f"{len(off)} case(s) off scale, > 1.3 u_max: " + "; ".join(off),
                                          width=80)
        ax.set(xlabel="velocity u / u_max (–)", ylabel="height y / L (–)", title=title, xlim=(0, 1.3))
        ax.title.set_fontsize(9)
        made.append(_finish(fig, ax, folder / "validation_poiseuille.png"))
    return made


# --------------------------------------------------------------------------------------------
# Stability maps (analysis/stability_maps.py)
# --------------------------------------------------------------------------------------------

def _fmt(v) -> str:
    """A tick label or title value: floats in %g, anything else as it prints."""
    if isinstance(v, (float, np.floating)):
        return f"{float(v):g}"
    return str(v)


COLOURS = {  # class or reason code -> colour
    "not_run": "#eeeeee", "stable": "#4daf4a", "failed": "#000000",
    1: "#e41a1c", 2: "#ff7f00", 3: "#984ea3", 4: "#a65628", 5: "#f781bf", 6: "#b2182b",
}


def _index_of(value: float, ticks: np.ndarray) -> float:
    """Position of value on a categorical axis of sorted ticks (log-interpolated, extrapolated)."""
    if not np.isfinite(value) or value <= 0:
        return math.inf if value == math.inf else math.nan
    t = np.log(np.asarray(ticks, dtype=float))
    x = math.log(value)
    if len(t) == 1:
        return 0.0 if abs(x - t[0]) < 1e-12 else (math.inf if x > t[0] else -math.inf)
    i = int(np.clip(np.searchsorted(t, x) - 1, 0, len(t) - 2))
    return i + (x - t[i]) / (t[i + 1] - t[i])


def _draw_edges(ax, panel, axis: str, steps: np.ndarray, n_visc: int) -> None:
    """The predicted edges of one panel, column by column: a line inside the axis range, a
    triangle at the top (bottom) edge when the prediction lies above (below) it."""
    lines = ([("safety_edge_rest", "-", -0.12), ("safety_edge_flow", "--", 0.12)]
             if axis == "model_safety" else [("dt_linear", "-", 0.0)])
    top, bottom = len(steps) - 0.5, -0.5
    for xi in range(n_visc):
        col = panel.isel(viscosity=xi)
        for var, style, dx in lines:
            vals = col[var].values
            val = float(np.nanmax(vals)) if np.isfinite(vals).any() or (vals == np.inf).any() else math.nan
            if math.isnan(val):
                continue
            yv = _index_of(val, steps) if val < math.inf else math.inf
            if bottom <= yv <= top:
                ax.plot([xi - 0.45, xi + 0.45], [yv, yv], style, color="black", lw=1.6)
            else:
                up = yv > top
                ax.plot([xi + dx], [top - 0.12 if up else bottom + 0.12], "^" if up else "v",
                        color="black", ms=5, mfc="white" if style == "--" else "black")
        published = 1.0 if axis == "model_safety" else float(np.nanmax(col["dt_adaptive0"].values))
        yp = _index_of(published, steps)
        if np.isfinite(yp) and bottom <= yp <= top:
            ax.plot([xi - 0.45, xi + 0.45], [yp, yp], ":", color="white", lw=2.0)


def stability_map_figure(ds, scenario: str, model: str, path: Path) -> Path | None:
    """One heat map of a stability map (stability_maps.stability_map) for one scene × model:
    viscosity across, the time-step axis up, one panel per stiffness × resolution (and any other
    swept key); colour = class or reason, text = time of divergence in √(L/g); lines = predicted
    edges. None when no case of that scene × model was run."""
    sub = ds.sel(scenario=scenario, model=model)
    if not (sub["status_class"].values >= 0).any():
        return None
    axis = step_axis(sub["status_class"].dims)
    if "viscosity" not in sub["status_class"].dims:
        sub = sub.expand_dims("viscosity")
    panel_dims = [d for d in sub["status_class"].dims if d not in (axis, "viscosity")]
    col_dim = "scenario_n_particles" if "scenario_n_particles" in panel_dims else None
    row_dims = [d for d in panel_dims if d != col_dim]
    rows = [dict(zip(row_dims, v)) for v in np.ndindex(*[sub.sizes[d] for d in row_dims])] or [{}]
    cols = list(range(sub.sizes[col_dim])) if col_dim else [None]
    fig, axes = plt.subplots(len(rows), len(cols), squeeze=False, layout="constrained",
                             figsize=(2.0 + 2.6 * len(cols) + 0.4 * sub.sizes["viscosity"] * len(cols),
                                      1.0 + 2.3 * len(rows)))
    visc = sub["viscosity"].values
    steps = np.sort(sub[axis].values.astype(float)) if axis else np.array([np.nan])
    used = set()
    for ri, rsel in enumerate(rows):
        for ci, col in enumerate(cols):
            ax = axes[ri, ci]
            sel = {d: i for d, i in rsel.items()}
            if col_dim:
                sel[col_dim] = col
            panel = sub.isel(sel)
            if axis:
                panel = panel.sortby(axis)
            cls = panel["status_class"].transpose(*( [axis] if axis else []), "viscosity").values
            code = panel["reason_code"].transpose(*([axis] if axis else []), "viscosity").values
            tds = panel["t_diverged_scaled"].transpose(*([axis] if axis else []), "viscosity").values
            cls, code, tds = np.atleast_2d(cls), np.atleast_2d(code), np.atleast_2d(tds)
            for yi in range(cls.shape[0]):
                for xi in range(cls.shape[1]):
                    c = int(cls[yi, xi])
                    key = {CLASSES["not_run"]: "not_run", CLASSES["stable"]: "stable",
                           CLASSES["failed"]: "failed"}.get(c, int(code[yi, xi]))
                    used.add(key)
                    ax.add_patch(plt.Rectangle((xi - 0.5, yi - 0.5), 1, 1,
                                               color=COLOURS.get(key, "#e41a1c"), ec="white", lw=1))
                    if c == CLASSES["diverged"] and np.isfinite(tds[yi, xi]):
                        ax.text(xi, yi, f"{tds[yi, xi]:.2g}", ha="center", va="center", fontsize=7,
                                color="white")
            if axis:
                _draw_edges(ax, panel, axis, steps, len(visc))
            ax.set_xlim(-0.5, len(visc) - 0.5)
            ax.set_ylim(-0.5, len(steps) - 0.5)
            ax.set_xticks(range(len(visc)), [_fmt(v) for v in visc], fontsize=8)
            ax.set_yticks(range(len(steps)), [_fmt(v) for v in steps], fontsize=8)
            if ri == len(rows) - 1:
                ax.set_xlabel(f"viscosity μ ({_units([model])['viscosity']})", fontsize=8)
            if ci == 0:
                ax.set_ylabel({"model_safety": "safety factor (–)", "model_dt": "fixed dt (s)"}.get(axis, ""), fontsize=8)
            title = ", ".join(f"{d.replace('model_', '').replace('scenario_', '')}={_fmt(sub[d].values[i])}"
                              for d, i in sel.items())
            cross = panel["viscosity_crossover"].values
            if np.isfinite(cross).any():
                title += f"\nviscous limit binds above μ ≈ {float(np.nanmax(cross)):.3g}"
            ax.set_title(title, fontsize=8)
    labels = {"not_run": "not run", "stable": "stable", "failed": "failed"}
    labels.update({k: f"diverged: {v}" for k, v in SHORT_REASONS.items()})
    handles = [Patch(color=COLOURS[k], label=labels[k]) for k in
               ["stable", 1, 2, 3, 4, 5, 6, "failed", "not_run"] if k in used]
    if axis == "model_safety":
        handles += [Line2D([], [], color="black", ls="-", label="predicted edge (linear, at rest)"),
                    Line2D([], [], color="black", ls="--", label="predicted edge (with the flow's speed)"),
                    Line2D([], [], color="grey", ls=":", lw=2, label="the default limits (safety 1)"),
                    Line2D([], [], color="black", ls="", marker="^", label="edge above the axis (open: with flow)")]
    elif axis == "model_dt":
        handles += [Line2D([], [], color="black", ls="-", label="predicted dt limit (linear)"),
                    Line2D([], [], color="grey", ls=":", lw=2, label="adaptive step at rest")]
    fig.legend(handles=handles, loc="outside right center", fontsize=8, frameon=False)
    fig.suptitle(f"stability: {scenario}, model {model} (numbers: time of divergence in √(L/g))", fontsize=10)
    return _save(fig, path, 110)


# --------------------------------------------------------------------------------------------
# Work-precision (analysis/work_precision.py)
# --------------------------------------------------------------------------------------------

def work_precision_figure(ds, path: Path) -> Path:
    """Error against stepping wall time (s), log-log, one panel per scene of the work-precision
    dataset (work_precision.to_dataset): a line per solver over its particle counts (dashed: the
    paper model; the same colour and marker for a solver in every panel), the Pareto front, the
    scene's target; one legend for the figure, a solver that never completed in a scene marked
    so in it."""
    scenes = list(ds["scene"].values)
    solvers = [str(v) for v in ds["solver"].values]
    cmap = plt.get_cmap("tab20")
    markers = "osD^v<>ph*Xd8"
    style = {sv: dict(color=cmap(i % 20), marker=markers[i % len(markers)],
                      ls="--" if sv.startswith("paper") else "-") for i, sv in enumerate(solvers)}
    fig, axes = plt.subplots(1, len(scenes), figsize=(5.0 * len(scenes) + 2.2, 4.4), squeeze=False,
                             layout="constrained")
    never = {sv: [] for sv in solvers}
    for ax, sc in zip(axes[0], scenes):
        c = ds.sel(scene=sc)
        for sv in solvers:
            w, e = c["wall_time"].sel(solver=sv).values, c["error"].sel(solver=sv).values
            ok = np.isfinite(w) & np.isfinite(e) & (e > 0) & (c["status"].sel(solver=sv).values == "completed")
            if ok.any():
                ax.loglog(w[ok], e[ok], ms=4, lw=1.2, **style[sv])
            elif any(str(v) for v in c["status"].sel(solver=sv).values):
                never[sv].append(str(sc))
        on = c["pareto"].values == 1
        w, e = c["wall_time"].values[on], c["error"].values[on]
        o = np.argsort(w)
        ax.step(w[o], e[o], "k-", where="post", lw=2, alpha=0.35)
        ax.axhline(float(c["target"]), color="r", ls=":")
        ax.set(title=f"{sc}: {str(c['target_name'].values)}", xlabel="stepping wall time (s)",
               ylabel="error (–)")
    handles = [Line2D([], [], ms=4, lw=1.2, **style[sv],
                      label=sv + (f" (diverged: {', '.join(never[sv])})" if never[sv] else ""))
               for sv in solvers]
    handles += [Line2D([], [], color="k", lw=2, alpha=0.35, label="Pareto front"),
                Line2D([], [], color="r", ls=":", label="target")]
    fig.legend(handles=handles, loc="outside right center", fontsize=7)
    return _save(fig, path, 110)


def scaling_figure(ds, path: Path) -> Path | None:
    """The scaling run of the work-precision dataset: ns per fluid particle-step against fluid
    particles, the naive O(N²) loop beside it, and the peak memory growth per particle (B) on a
    second axis; None when the dataset holds no scaling run."""
    if "size" not in ds.coords:
        return None
    fig, ax = plt.subplots(figsize=(6, 4), layout="constrained")
    ax.loglog(ds["size"], ds["scaling_ns_per_particle_step"], "o-", label="sphsweep wcsph (1 thread)")
    if "naive_size" in ds.coords:
        ax.loglog(ds["naive_size"], 1e9 / ds["naive_particle_steps_per_s"], "s--", label="naive O(N²) numpy")
    ax2 = ax.twinx()
    ax2.semilogx(ds["size"], ds["scaling_bytes_per_particle"], "g^:", label="peak memory per particle")
    ax2.set_ylabel("peak memory growth per particle (B)", color="g")
    ax.set(xlabel="fluid particles (dam break)", ylabel="ns per fluid particle-step")
    ax.legend(fontsize=7, loc="upper left")
    return _save(fig, path, 110)
