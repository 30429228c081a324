"""Comparison figures from a gathered sweep: the Fig. 1 grid, kinetic energy, the dam's front."""

from importlib import resources
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def martin_moyce() -> np.ndarray:
    """Martin & Moyce (1952) surge front, columns T and Z/a (the packaged CSV with its citation)."""
    text = resources.files("sphsweep.data").joinpath("martin_moyce_1952_front.csv").read_text()
    rows = [line for line in text.splitlines() if line and not line.startswith("#")][1:]
    return np.array([[float(v) for v in r.split(",")] for r in rows])


def _cases(sweep, keep=("scenario", "viscosity")):
    """Iterate (labels dict, dataset of one case) over every case present."""
    dims = [d for d in sweep["status"].dims]
    stacked = sweep["status"].stack(case=dims)
    for idx in range(stacked.sizes["case"]):
        sel = {d: stacked["case"].values[idx][i] for i, d in enumerate(dims)}
        st = str(sweep["status"].sel(sel).values)
        if not st:
            continue
        yield sel, sweep.sel(sel)


def snapshots_grid(sweep, path: Path, snapshot: int = 1) -> Path:
    """Scenario rows × viscosity columns of particle snapshots coloured by speed (one per model).

    snapshot picks which of each case's snapshots (evenly spaced over its run) is drawn; the
    default, the second of four, is half-way through, while the flow is still moving.
    """
    scen = list(sweep["scenario"].values)
    visc = list(sweep["viscosity"].values)
    models = list(sweep["model"].values) if "model" in sweep.dims else [None]
    fig, axes = plt.subplots(len(scen), len(visc) * len(models), squeeze=False,
                             figsize=(3.4 * len(visc) * len(models) + 1, 2.2 * len(scen) + 0.6),
                             layout="constrained")
    # The 99th percentile: a few splash particles would otherwise wash the colours out.
    vmax = float(np.nanpercentile(sweep["particle_speed"].values, 99)) if "particle_speed" in sweep else 1.0
    sc = None
    for i, s in enumerate(scen):
        for m_i, m in enumerate(models):
            for j, v in enumerate(visc):
                ax = axes[i, m_i * len(visc) + j]
                sel = {"scenario": s, "viscosity": v}
                if m is not None:
                    sel["model"] = m
                case = sweep.sel(sel)
                for extra in [d for d in case["status"].dims]:
                    case = case.isel({extra: 0})
                status = str(case["status"].values)
                title = f"{s}, μ={v:g}" + (f", {m}" if m else "")
                ax.set_title(title + ("" if status in ("completed", "") else f" [{status}]"), fontsize=9)
                ax.set_aspect("equal")
                if "particle_x" not in case or not np.isfinite(case["particle_x"]).any():
                    ax.text(0.5, 0.5, status or "no data", ha="center", transform=ax.transAxes)
                    continue
                snaps = case["particle_x"].dropna("snapshot", how="all")
                avail = snaps["snapshot"].values
                k = avail[min(snapshot, len(avail) - 1)] if snapshot >= 0 else avail[snapshot]
                x = case["particle_x"].sel(snapshot=k).values
                y = case["particle_y"].sel(snapshot=k).values
                sp = case["particle_speed"].sel(snapshot=k).values
                ok = np.isfinite(x)
                sc = ax.scatter(x[ok], y[ok], c=sp[ok], s=4, cmap="viridis", vmin=0, vmax=vmax)
                t = float(case["snapshot_time"].sel(snapshot=k).values)
                ax.text(0.02, 0.95, f"t = {t:.3g} s", transform=ax.transAxes, fontsize=8, va="top")
                xmax = float(np.nanmax(sweep["particle_x"].values))
                ax.set_xlim(0, max(xmax, 1e-9) * 1.02)
                ax.set_ylim(0, 0.6 * max(xmax, 1e-9))
    if sc is not None:
        fig.colorbar(sc, ax=axes, shrink=0.6, label="speed")
    fig.suptitle("Fig. 1: scenes × viscosities, particles coloured by speed")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def kinetic_energy(sweep, path: Path) -> Path:
    """Kinetic energy against time for every case."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for sel, case in _cases(sweep):
        ke = case["kinetic_energy"]
        for extra in ke.dims:
            if extra != "time":
                ke = ke.isel({extra: 0})
        label = ", ".join(f"{k}={v}" for k, v in sel.items())
        ax.plot(ke["time"], ke, label=label)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("kinetic energy (J/m)")
    ax.set_yscale("symlog", linthresh=1e-6)
    ax.legend(fontsize=7)
    fig.set_layout_engine("constrained")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def dam_front(sweep, path: Path) -> Path | None:
    """The dam's surge front Z/a against T = t√(2g/a), with Martin & Moyce's data."""
    if "front_z_over_a" not in sweep or "dam" not in list(sweep["scenario"].values):
        return None
    fig, ax = plt.subplots(figsize=(6, 4))
    data = martin_moyce()
    ax.plot(data[:, 0], data[:, 1], "ko", label="Martin & Moyce 1952 (n² = 2)")
    for sel, case in _cases(sweep.sel(scenario=["dam"])):
        z = case["front_z_over_a"]
        t = case["t_nondim"]
        for extra in z.dims:
            if extra != "time":
                z, t = z.isel({extra: 0}), t.isel({extra: 0})
        ax.plot(t, z, label=", ".join(f"{k}={v}" for k, v in sel.items() if k != "scenario"))
    ax.set_xlim(0, 4)
    ax.set_ylim(1, 5)
    ax.set_xlabel("T = t √(2g/a)")
    ax.set_ylabel("Z / a")
    ax.legend(fontsize=7)
    fig.set_layout_engine("constrained")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
