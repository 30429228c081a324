"""The sweep figures (analysis/plots.py) drawn from small synthetic sweeps shaped as gather()
writes them: what each figure holds (panels, their order, labels with units, legends in words,
nozzles) and which files a sweep gets. Each test reads the matplotlib figure itself: plots._save
is replaced by a recorder that still writes the file."""

import json
import re

import matplotlib
import matplotlib.image
import numpy as np
import pytest
import xarray as xr

matplotlib.use("Agg")
from matplotlib.patches import Rectangle  # noqa: E402

from sphsweep.analysis import plots  # noqa: E402
from sphsweep.io.dataset import gather  # noqa: E402

T = np.linspace(0.0, 2.0, 41)  # s
N_PART = 60
# Nozzle geometry as scenes/streams.py builds it (m, s): one nozzle, or three opening in turn.
NOZZLES = {"single_stream": dict(x=[0.3], y=[0.6], start=[0.0], stop=[1.2]),
           "multi_stream": dict(x=[0.2, 0.5, 0.8], y=[0.6, 0.5, 0.7], start=[0.0, 0.7, 1.4],
                                stop=[0.4, 1.1, np.nan])}


def case(scene: str, mu: float, n_snap: int = 4, rng=None, x_max: float = 0.99) -> xr.Dataset:
    """One case's diagnostics.nc contents: diagnostics on time, snapshots on (snapshot,
    particle) with the fluid between x = 0.01 m and x_max in a tank 1 m wide, nozzles on nozzle
    (stream scenes only)."""
    rng = rng or np.random.default_rng(0)
    ke = 100.0 * (1 - np.exp(-T / 0.1)) * np.exp(-T * mu)  # J/m, 0 at the start
    snap_t = 2.0 * (np.arange(n_snap) + 1) / n_snap
    ds = xr.Dataset(
        {"kinetic_energy": ("time", ke, {"units": "J m-1"}),
         "density_error_max": ("time", 0.05 + 0.01 * np.sin(T), {"units": "1"}),
         "density_error_bulk_p99": ("time", 0.01 + 0.001 * T, {"units": "1"}),
         "spray_fraction": ("time", 0.02 * T, {"units": "1"}),
         "particle_x": (("snapshot", "particle"), rng.uniform(0.01, x_max, (n_snap, N_PART))),
         "particle_y": (("snapshot", "particle"), rng.uniform(0.0, 0.3, (n_snap, N_PART))),
         "particle_speed": (("snapshot", "particle"), rng.uniform(0.0, 2.0, (n_snap, N_PART))),
         "snapshot_time": ("snapshot", snap_t)},
        coords={"time": T, "snapshot": np.arange(n_snap), "particle": np.arange(N_PART)},
        attrs={"status": "completed", "info_dx": 0.02, "info_tank_width": 1.0})
    if scene == "dam":
        ds["front_z_over_a"] = ("time", 1 + 1.5 * T)
        ds["t_nondim"] = ("time", T * np.sqrt(2 * 9.81 / 0.25))
    if scene in NOZZLES:
        nz = NOZZLES[scene]
        ds = ds.assign_coords(nozzle=np.arange(len(nz["x"])))
        for k in ("x", "y", "start", "stop"):
            ds[f"nozzle_{k}"] = ("nozzle", np.array(nz[k], dtype=float))
        ds["nozzle_width"] = ("nozzle", np.full(len(nz["x"]), 0.1))
    return ds


def gathered(folder, cases: dict) -> xr.Dataset:
    """Write each {coords: dataset} as a case's diagnostics.nc and gather them as a sweep does
    (io.dataset.gather), so the figures see the dimensions and fill values a real sweep has."""
    for n, (coords, ds) in enumerate(cases.items()):
        d = folder / f"case{n}"
        d.mkdir(parents=True)
        ds.attrs["sweep_coords"] = json.dumps(dict(coords))
        ds.to_netcdf(d / "diagnostics.nc")
    return gather(folder)


def sweep(folder, scenes, viscosities=(0.25, 2.5), models=("wcsph",), **kw) -> xr.Dataset:
    """The Fig. 1 kind of sweep: every scene × viscosity × model (kw: case's)."""
    return gathered(folder / "cases", {(("scenario", s), ("viscosity", v), ("model", m)): case(s, v, **kw)
                                       for s in scenes for v in viscosities for m in models})


@pytest.fixture
def figures(monkeypatch):
    """Every figure the plots module saves, {file name: figure}; the file is created empty (drawing
    is test_the_fig1_png_is_drawn's: 30 panels take a second)."""
    seen = {}

    def record(fig, path, dpi):
        path.touch()
        seen[path.name] = fig
        return path

    monkeypatch.setattr(plots, "_save", record)
    return seen


def texts(fig) -> list[str]:
    """Every string drawn in a figure: titles, labels, annotations, legends, tick labels excepted."""
    out = [t.get_text() for t in fig.findobj(matplotlib.text.Text)]
    return [t for t in out if t.strip()]


def panels(fig) -> list:
    """The visible data panels (scatter or line axes, not colour bars or grid spacers)."""
    return [ax for ax in fig.axes if ax.get_visible() and (ax.collections or ax.lines)
            and ax.get_label() != "<colorbar>"]


UNIT = re.compile(r"\((m|s|m/s|J/m|Pa·s|%|–|% of fluid particles)\)$")


def test_fig1_grid_rows_in_the_reports_order_with_times_and_units(tmp_path, figures):
    made = plots.snapshot_figures(sweep(tmp_path, ["dam", "single_stream", "multi_stream"]), tmp_path)
    assert [p.name for p in made] == ["fig1_snapshots.png"]
    fig = figures["fig1_snapshots.png"]
    heads = [t.get_text() for t in fig.findobj(matplotlib.text.Annotation)]
    assert heads == ["(a) dam break, μ = 0.25 Pa·s", "(b) dam break, μ = 2.5 Pa·s",
                     "(c) single stream, μ = 0.25 Pa·s", "(d) single stream, μ = 2.5 Pa·s",
                     "(e) multi stream, μ = 0.25 Pa·s", "(f) multi stream, μ = 2.5 Pa·s"]
    drawn = panels(fig)
    assert len(drawn) == 3 * 2 * 4
    # Each panel is one snapshot, titled with its time, all of a scene's four times in order.
    times = [ax.get_title().strip() for ax in drawn[:4]]
    assert times == ["t = 0.50 s", "t = 1.00 s", "t = 1.50 s", "t = 2.00 s"]
    assert all(len(ax.collections[0].get_offsets()) == N_PART for ax in drawn)
    xl = {ax.get_xlabel() for ax in drawn if ax.get_xlabel()}
    yl = {ax.get_ylabel() for ax in drawn if ax.get_ylabel()}
    assert xl == {"x (m)"} and yl == {"y (m)"}
    # The x label only under the bottom row, the y label only left of each row (shared axes).
    assert sum(bool(ax.get_xlabel()) for ax in drawn) == 2 * 4
    assert sum(bool(ax.get_ylabel()) for ax in drawn) == 3
    bars = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
    assert len(bars) == 1 and bars[0].get_ylabel() == "speed (m/s)"
    assert "Fig. 1" in fig.get_suptitle()


def test_the_fig1_png_is_drawn(tmp_path):
    """The real writer: a PNG as wide as 2 × 4 panels and 3 rows make it."""
    made = plots.snapshot_figures(sweep(tmp_path, ["dam", "single_stream", "multi_stream"]), tmp_path)
    img = matplotlib.image.imread(made[0])
    h, w = img.shape[:2]
    assert made[0].stat().st_size > 50_000 and 1.8 < w / h < 3.5, (w, h)


def test_fig1_grid_draws_each_nozzle_in_its_state(tmp_path, figures):
    plots.snapshot_figures(sweep(tmp_path, ["dam", "single_stream", "multi_stream"]), tmp_path)
    drawn = panels(figures["fig1_snapshots.png"])
    nozzles = [[p for p in ax.patches if isinstance(p, Rectangle)] for ax in drawn]
    # Rows: dam (no nozzle), single stream (one), multi stream (three), 8 panels each.
    assert [len(n) for n in nozzles] == [0] * 8 + [1] * 8 + [3] * 8
    face = {name: matplotlib.colors.to_rgba(c) for name, c in plots.NOZZLES.items()}
    multi = nozzles[16:20]  # μ = 0.25 at t = 0.5, 1.0, 1.5, 2.0 s
    states = [[next(k for k, c in face.items() if np.allclose(p.get_facecolor(), c)) for p in panel]
              for panel in multi]
    assert states[0] == ["spent", "not yet open", "not yet open"]  # the first poured until 0.4 s
    assert states[1] == ["spent", "pouring", "not yet open"]
    assert states[2] == ["spent", "spent", "pouring"]
    assert states[3] == ["spent", "spent", "pouring"]  # still pouring at the end (stop NaN)
    # Drawn where the data puts it: centred on nozzle_x, its base at nozzle_y.
    p = nozzles[8][0]
    assert abs(p.get_x() + 0.5 * p.get_width() - 0.3) < 1e-12 and p.get_y() == 0.6
    legend = figures["fig1_snapshots.png"].legends[0]
    assert [t.get_text() for t in legend.get_texts()] == [
        "nozzle not yet open", "nozzle pouring", "nozzle spent"]


def test_dam_only_sweep_writes_only_its_row_and_not_fig1(tmp_path, figures):
    sw = sweep(tmp_path, ["dam"], x_max=0.4)
    made = plots.snapshot_figures(sw, tmp_path)
    assert [p.name for p in made] == ["snapshots.png"]
    assert not (tmp_path / "fig1_snapshots.png").exists()
    fig = figures["snapshots.png"]
    assert [t.get_text() for t in fig.findobj(matplotlib.text.Annotation)] == [
        "(a) dam break, μ = 0.25 Pa·s", "(b) dam break, μ = 2.5 Pa·s"]
    assert len(panels(fig)) == 2 * 4
    assert not fig.legends  # no nozzle key without nozzles
    # The whole tank, although the water has not reached the far wall.
    assert all(ax.get_xlim() == (0.0, 1.0) for ax in panels(fig))
    assert "Fig. 1" not in fig.get_suptitle()


def test_no_fig1_scene_no_snapshot_figure(tmp_path, figures):
    sw = gathered(tmp_path / "cases", {(("scenario", "hydrostatic"), ("viscosity", 0.25), ("model", "wcsph")):
                                       case("dam", 0.25)})
    assert plots.snapshot_figures(sw, tmp_path) == []
    assert not list(tmp_path.glob("*.png"))


def test_a_sweep_over_models_gives_one_grid_per_model(tmp_path, figures):
    made = plots.snapshot_figures(sweep(tmp_path, ["dam", "single_stream", "multi_stream"],
                                        models=("paper", "wcsph")), tmp_path)
    assert sorted(p.name for p in made) == ["fig1_snapshots_model=paper.png",
                                            "fig1_snapshots_model=wcsph.png"]
    paper = figures["fig1_snapshots_model=paper.png"]
    # paper's numbers are in the report's (unnamed) units, never called metres.
    assert {ax.get_xlabel() for ax in panels(paper) if ax.get_xlabel()} == {"x (model length unit)"}
    assert "model paper" in paper.get_suptitle()


def test_kinetic_energy_panels_per_scene_log_axis_and_styles(tmp_path, figures):
    sw = sweep(tmp_path, ["dam", "single_stream", "multi_stream"])
    plots.kinetic_energy(sw, tmp_path / "kinetic_energy.png")
    fig = figures["kinetic_energy.png"]
    axes = panels(fig)
    assert [ax.get_title() for ax in axes] == ["dam break", "single stream", "multi stream"]
    assert all(ax.get_yscale() == "log" for ax in axes)  # not symlog
    assert axes[0].get_ylabel() == "kinetic energy (J/m)"
    assert all(ax.get_xlabel() == "time (s)" for ax in axes)
    for ax in axes:
        styles = {(ln.get_color(), ln.get_linestyle()) for ln in ax.lines}
        assert len(styles) == len(ax.lines) == 2  # told apart by colour and by dash
        assert len({ln.get_linestyle() for ln in ax.lines}) == 2
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert legend == ["μ = 0.25 Pa·s", "μ = 2.5 Pa·s"]
    # The log axis starts where the energy is, not at a symlog's linear band around 0.
    lo, hi = axes[0].get_ylim()
    assert 0.1 < lo < 1.0 and 100.0 < hi < 1e3  # the data: 0.67 to 100 J/m


def test_density_error_figure(tmp_path, figures):
    sw = sweep(tmp_path, ["dam", "multi_stream"])
    plots.density_error(sw, tmp_path / "density_error.png")
    fig = figures["density_error.png"]
    axes = panels(fig)
    assert len(axes) == 3 * 2
    assert [ax.get_title() for ax in axes[:2]] == ["dam break", "multi stream"]  # report's order
    ylabels = [ax.get_ylabel() for ax in axes if ax.get_ylabel()]
    assert len(ylabels) == 3 and all(UNIT.search(y) for y in ylabels), ylabels
    assert "bulk" in ylabels[1] and "spray" in ylabels[2]
    # The data in %: the max error of the dam at t = 0 was 0.05.
    assert axes[0].lines[0].get_ydata()[0] == pytest.approx(5.0)
    assert [ax.get_yscale() for ax in axes] == ["log", "log", "log", "log", "linear", "linear"]


def test_legends_in_words_not_raw_keys(tmp_path, figures):
    """A sweep over the particle count and a tiny viscosity: legends say N = … particles and
    μ = 3.54 × 10⁻⁷ Pa·s, never scenario_n_particles=1600 or viscosity=3.53553e-07."""
    sw = gathered(tmp_path / "cases", {
        (("scenario", "dam"), ("viscosity", 3.53553e-07), ("model", "wcsph"), ("scenario_n_particles", n)):
        case("dam", 3.53553e-07) for n in (400, 1600)})
    assert "scenario_n_particles" in sw["status"].dims
    plots.kinetic_energy(sw, tmp_path / "ke.png")
    plots.dam_front(sw, tmp_path / "front.png")
    for name in ("ke.png", "front.png"):
        words = texts(figures[name])
        assert "μ = 3.54 × 10⁻⁷ Pa·s, N = 400 particles" in words, words
        assert not any("=" in w and re.search(r"[a-z_]+=[0-9a-z]", w) for w in words), words
        assert not any("e-07" in w for w in words)


def test_every_sweep_axis_is_labelled_with_units(tmp_path, figures):
    sw = sweep(tmp_path, ["dam", "single_stream", "multi_stream"])
    plots.snapshot_figures(sw, tmp_path)
    plots.kinetic_energy(sw, tmp_path / "kinetic_energy.png")
    plots.density_error(sw, tmp_path / "density_error.png")
    plots.dam_front(sw, tmp_path / "dam_front.png")
    assert len(figures) == 4
    for name, fig in figures.items():
        labels = [lb for ax in fig.axes if ax.get_visible()
                  for lb in (ax.get_xlabel(), ax.get_ylabel()) if lb]
        assert labels and all(UNIT.search(lb) for lb in labels), (name, labels)


def hydrostatic_sweep(folder, p_over_ref: np.ndarray) -> xr.Dataset:
    """A hydrostatic case whose probes read p_over_ref × ρ0 g H at the end."""
    depth = np.array([0.1, 0.3, 0.5, 0.7, 0.9])
    water = 1000 * 9.81 * 0.5 * depth  # ρ0 g (H − y), Pa
    # The model's own column: a compressible one sits lower, by 1 % of ρ0 g H at the surface here.
    exact = water - 0.01 * 1000 * 9.81 * 0.5 * (1 - depth)
    probe = p_over_ref * 1000 * 9.81 * 0.5  # Pa
    ds = xr.Dataset({"pressure_probe": (("time", "probe_depth"), np.tile(probe, (3, 1))),
                     "pressure_exact": (("time", "probe_depth"), np.tile(exact, (3, 1))),
                     "pressure_incompressible": (("time", "probe_depth"), np.tile(water, (3, 1))),
                     "kinetic_energy": ("time", np.ones(3))},
                    coords={"time": [0.0, 0.5, 1.0], "probe_depth": depth}, attrs={"status": "completed"})
    return gathered(folder, {(("scenario", "hydrostatic"), ("viscosity", 0.25), ("model", "wcsph")): ds})


def test_hydrostatic_reference_is_the_diagonal(tmp_path, figures):
    """p = ρ0 g (H − y): p/(ρ0 g H) equals depth/H, so the exact line runs from the surface
    (0, 0) to the floor (1, 1), and an exact simulation's probes lie on it (it was drawn as
    1 − depth/H, crossing them)."""
    depth = np.array([0.1, 0.3, 0.5, 0.7, 0.9])
    made = plots.validation_figures(hydrostatic_sweep(tmp_path / "cases", depth), tmp_path)
    assert [p.name for p in made] == ["validation_hydrostatic.png"]
    ax = figures["validation_hydrostatic.png"].axes[0]
    exact, column, probes = ax.lines[0], ax.lines[1], ax.lines[2]
    assert exact.get_label().startswith("incompressible")
    # The model's own column at rest, dashed, scaled by ρ0 g H like the probes.
    np.testing.assert_allclose(column.get_xdata(), depth - 0.01 * (1 - depth))
    assert column.get_linestyle() == "--"
    np.testing.assert_allclose(probes.get_xdata(), depth)
    # Every probe on the exact line: x = y along it.
    np.testing.assert_allclose(np.interp(probes.get_ydata(), exact.get_ydata(), exact.get_xdata()),
                               probes.get_xdata())
    assert ax.get_ylim() == (1.0, 0.0)  # depth grows downwards, the surface at the top
    assert UNIT.search(ax.get_xlabel()) and UNIT.search(ax.get_ylabel())


def test_a_run_records_where_its_nozzles_are_and_when_they_poured():
    """diagnostics.nc's nozzles (io.dataset.case_dataset from the emitter table after a run): the
    scene's positions, and each nozzle's last row at the time the fluid count stopped growing."""
    from sphsweep.core.models import get_model
    from sphsweep.core.solver import Solver
    from sphsweep.io.dataset import case_dataset
    from sphsweep.scenes import get_scene

    # 30 particles: 10 a nozzle, one across (0.1 L wide at dx = L/15), pouring at √(gL), 10 rows
    # 0.021 s apart (0.19 s a nozzle); opened at 0, 0.32 and 0.64 s, apart enough to tell them apart.
    case = get_scene("multi_stream").build(get_model("wcsph"), 0.25, n_particles=30, speed=1.0,
                                           start=(0.0, 1.0, 2.0))
    s = Solver(case.particles, case.domain, case.params, case.emitters)
    times, active = [], []

    def count(sv):
        times.append(sv.t)
        active.append(int(sv.state.fluid.sum()))

    s.run(0.66, [count], every=0.002)
    ds = case_dataset(np.array(times), [{"n_active": n} for n in active], [], {}, emitters=case.emitters)
    np.testing.assert_allclose(ds["nozzle_x"].values, [0.2, 0.5, 0.8])
    np.testing.assert_allclose(ds["nozzle_y"].values, [0.6, 0.5, 0.7])
    np.testing.assert_allclose(ds["nozzle_width"].values, [0.1, 0.1, 0.1])
    start = ds["nozzle_start"].values
    np.testing.assert_allclose(start, np.array([0.0, 1.0, 2.0]) * np.sqrt(1.0 / 9.81))
    assert ds["nozzle_x"].attrs["units"] == "m" and ds["nozzle_stop"].attrs["units"] == "s"
    stop = ds["nozzle_stop"].values
    # The first two poured all ten rows, the last 9 row intervals after they opened.
    interval = case.info["dx"] / case.info["stream_speed"]
    np.testing.assert_allclose(stop[:2], start[:2] + 9 * interval, rtol=1e-9)
    # The third opened at 0.64 s and still pours at 0.66 s: no stop time.
    assert np.isnan(stop[2])
    # The fluid count grows until each stop and holds between a stop and the next opening.
    t, n = np.array(times), np.array(active)
    assert n[t < stop[0] - 0.002].max() < 10 and set(n[(t > stop[0]) & (t < start[1])]) == {10}
    assert n[t < stop[1] - 0.002].max() < 20 and set(n[(t > stop[1]) & (t < start[2])]) == {20}
    assert n[-1] > 20


def test_a_large_sweep_gets_one_grid_per_model_and_few_lines_in_the_legend(tmp_path, figures):
    """The stability map's kind of sweep (here 2 models × 3 safety factors × 2 particle counts ×
    2 viscosities of the dam): one snapshot grid per model at the first value of the other keys,
    saying so, and an energy legend by viscosity, not 24 entries."""
    cases = {(("scenario", "dam"), ("viscosity", v), ("model", m), ("model_safety", f),
              ("scenario_n_particles", n)): case("dam", v)
             for v in (0.25, 2.5) for m in ("paper", "wcsph") for f in (0.5, 1.0, 2.0) for n in (500, 2000)}
    sw = gathered(tmp_path / "cases", cases)
    made = plots.snapshot_figures(sw, tmp_path)
    assert sorted(p.name for p in made) == ["snapshots_model=paper.png", "snapshots_model=wcsph.png"]
    title = figures["snapshots_model=wcsph.png"].get_suptitle()
    assert "safety factor 0.5" in title and "N = 500 particles" in title and "sweep.nc" in title
    plots.kinetic_energy(sw, tmp_path / "kinetic_energy.png")
    fig = figures["kinetic_energy.png"]
    ax = panels(fig)[0]
    assert len(ax.lines) == 24 and "24 cases" in ax.get_title()
    # Paper's viscosities are in its own units, its lines in another dash.
    assert [t.get_text() for t in fig.legends[0].get_texts()] == [
        "μ = 0.25 model viscosity unit, model paper", "μ = 0.25 Pa·s, model wcsph",
        "μ = 2.5 model viscosity unit, model paper", "μ = 2.5 Pa·s, model wcsph"]
    assert len({(ln.get_color(), ln.get_linestyle()) for ln in ax.lines}) == 4
