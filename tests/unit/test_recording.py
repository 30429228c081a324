"""The Rerun recording as the viewer shows it, read back from the file: gravity points down the
screen, the view is fixed to the region the fluid can reach, the speed colour key is stated and
drawn, and there is one titled plot with units per diagnostic the scene has (no empty panels)."""

import numpy as np
import pytest
import rerun as rr
from rerun.chunk import RrdReader

from sphsweep.core.models import get_model
from sphsweep.core.solver import Solver
from sphsweep.diagnostics import sample
from sphsweep.io import recording
from sphsweep.io.recording import Recording, _viridis, panel_name, particle_frames, units_text
from sphsweep.scenes import get_scene

SCENES = {"dam": dict(n_particles=200), "single_stream": dict(n_particles=200)}


@pytest.fixture(scope="module", autouse=True)
def strict():
    # Rerun logs and swallows a wrong argument by default: a bad blueprint would pass silently.
    rr.set_strict_mode(True)
    yield
    rr.set_strict_mode(False)


def record(tmp_path, scene: str, outputs: int = 6):
    """Record `outputs` outputs of a short run of `scene` (wcsph, μ = 0.25 Pa·s) as the app does.

    Returns the file, the case and, per logged frame, the fluid pressures (Pa) in logged order.
    """
    case = get_scene(scene).build(get_model("wcsph"), 0.25, **SCENES[scene])
    coords = dict(scenario=scene, viscosity=0.25, model="wcsph")
    rec = Recording(tmp_path / f"{scene}.rrd", case, coords, speed_scale=case.info["expected_speed"])
    solver = Solver(case.particles, case.domain, case.params, case.emitters)
    pressures = []

    def observe(sv):
        k = len(pressures)
        pressures.append(sv.state.p[sv.state.fluid].copy())
        rec.log(k, sv.t, sv.state, sample(sv, case))

    solver.run((outputs - 1) * case.output_every, [observe], every=case.output_every)
    rec.close()
    return tmp_path / f"{scene}.rrd", case, pressures


@pytest.fixture(scope="module")
def dam(tmp_path_factory):
    return record(tmp_path_factory.mktemp("dam"), "dam")


@pytest.fixture(scope="module")
def stream(tmp_path_factory):
    return record(tmp_path_factory.mktemp("stream"), "single_stream")


def data(path):
    """{entity: [(frame or None, {component: value})]} of the recording's chunks."""
    out = {}
    for chunk in RrdReader(str(path)).store().stream():
        rb = chunk.to_record_batch()
        names = [n for n in rb.schema.names if ":" in n]
        frames = rb.column("frame").to_pylist() if "frame" in rb.schema.names else [None] * rb.num_rows
        for i, f in enumerate(frames):
            out.setdefault(str(chunk.entity_path), []).append(
                (f, {n: rb.column(n)[i].as_py() for n in names}))
    return out


def blueprint(path):
    """{entity: {component: value}} of the file's default blueprint."""
    reader = RrdReader(str(path))
    (store,) = reader.blueprints()
    out = {}
    for chunk in reader.stream(store=store):
        rb = chunk.to_record_batch()
        for n in rb.schema.names:
            if ":" in n:
                out.setdefault(str(chunk.entity_path), {})[n] = rb.column(n)[-1].as_py()
    return out


def views(bp) -> dict:
    """{display name: (class, origin, view entity)} of the blueprint's views."""
    return {c["ViewBlueprint:display_name"][0]: (c["ViewBlueprint:class_identifier"][0],
                                                  c["ViewBlueprint:space_origin"][0], e)
            for e, c in bp.items() if "ViewBlueprint:display_name" in c}


def screen_y(d, y):
    """Where physical heights y (m) land in the 2D view (its y points down the screen)."""
    (_, c), = d["/tank"]
    return c["Transform3D:scale"][0][1] * np.asarray(y)


def test_gravity_points_down_the_screen(dam):
    path, case, pressures = dam
    d = data(path)
    frames = sorted((f, np.array(c["Points2D:positions"])) for f, c in d["/tank/particles"])
    assert [f for f, _ in frames] == list(range(6))
    # The highest-pressure tenth of the column at rest (the floor's) lies lowest on the screen:
    # largest y. (The start is hydrostatic: ρ0 g H ≈ 4900 Pa at the floor.)
    x = frames[0][1]
    p = pressures[0]
    assert p.shape == (x.shape[0],) and p.max() > 4000.0
    deep = p >= np.quantile(p, 0.9)
    sy = screen_y(d, x[:, 1])
    assert sy[deep].mean() > sy[~deep].mean() + 0.2
    # The column falls: its centre of mass moves down the screen, and the floor wall is drawn
    # below every particle.
    assert screen_y(d, frames[-1][1][:, 1]).mean() > screen_y(d, frames[0][1][:, 1]).mean() + 0.01
    (_, walls), = d["/tank/walls"]
    floor = max(screen_y(d, [pt[1] for s in walls["LineStrips2D:strips"] for pt in s]))
    assert floor >= sy.max()


def test_dam_view_is_fitted_and_named(dam):
    path, case, _ = dam
    bp = views(blueprint(path))
    (name,) = [n for n, (cls, _, _) in bp.items() if cls == "2D"]
    assert name == "dam · μ = 0.25 Pa·s · wcsph — colour: speed 0–3.1 m/s, viridis"
    bounds = blueprint(path)[bp[name][2] + "/VisualBounds2D"]["VisualBounds2D:range"][0]
    d = data(path)
    # The tank's width, and in height twice the 0.5 m column with the colour bar above it, not the
    # 3 m walls: on the screen (y down) from above 1 m to just below the floor.
    assert bounds["x_range"][0] < 0.0 and 1.0 < bounds["x_range"][1] < 1.1
    top, floor = screen_y(d, [2 * case.info["column_height"], 0.0])
    assert top == -1.0 and top - 0.2 < bounds["y_range"][0] < top
    assert floor < bounds["y_range"][1] < floor + 0.1
    assert [pt for _, c in d["/tank/colour_key/labels"] for pt in c["Points2D:labels"]] == \
        ["speed", "0", "3.1 m/s"]
    rec, = RrdReader(str(path)).recordings()
    assert rec.application_id == "sphsweep dam mu 0_25 wcsph"  # as given: Rerun rewrites none
    (_, props), = [r for r in d["/__properties"] if "RecordingInfo:name" in r[1]]
    assert props["RecordingInfo:name"] == ["dam · μ = 0.25 Pa·s · wcsph"]


def plots(path) -> dict:
    """{panel name: origin} of the time-series views."""
    return {n: o for n, (cls, o, _) in views(blueprint(path)).items() if cls == "TimeSeries"}


@pytest.mark.parametrize("scene, has, lacks", [
    ("dam", ["surge front position (m)", "column height at the back wall (m)"], ["pool height (m)"]),
    ("single_stream", ["pool height (m)"],
     ["surge front position (m)", "column height at the back wall (m)"]),
])
def test_one_titled_panel_per_diagnostic_of_the_scene(scene, has, lacks, dam, stream):
    path = (dam if scene == "dam" else stream)[0]
    p = plots(path)
    common = ["kinetic energy (J/m)", "potential energy (J/m)", "max speed (m/s)",
              "max density error |ρ−ρ0|/ρ0", "time step (s)"]
    assert sorted(p) == sorted(common + has) and not set(lacks) & set(p)
    bp = blueprint(path)
    d = data(path)
    for name, origin in p.items():
        e = views(bp)[name][2]
        assert bp[e + "/PlotLegend"]["PlotLegend:visible"] == [False]  # the title says it
        values = [c["Scalars:scalars"] for f, c in d[origin] if f is not None]
        assert len(values) == 6 and all(np.isfinite(v).all() for v in values), name


def test_stream_view_reaches_the_nozzle_not_the_walls(stream):
    path, case, _ = stream
    bp = blueprint(path)
    (name,) = [n for n, (cls, _, _) in views(bp).items() if cls == "2D"]
    assert name.startswith("single_stream · μ = 0.25 Pa·s · wcsph — colour: speed 0–")
    y = bp[views(bp)[name][2] + "/VisualBounds2D"]["VisualBounds2D:range"][0]["y_range"]
    # Nozzle at 0.6 m, the view 0.1 m above it plus the colour bar; the walls are 3 m high.
    assert -0.9 < y[0] < -0.7 and 0.0 < y[1] < 0.1
    # The nozzle is drawn where the stream leaves it, inside the view.
    d = data(path)
    (_, c), = d["/tank/nozzles"]
    (strip,) = c["LineStrips2D:strips"]
    assert np.allclose(screen_y(d, [pt[1] for pt in strip]), -0.6) and y[0] < -0.6 < y[1]
    assert len(particle_frames(path)) == 6


def test_slow_particles_stand_out_on_the_dark_theme():
    def luminance(rgb):
        c = np.asarray(rgb, float) / 255
        c = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
        return c @ [0.2126, 0.7152, 0.0722]

    background = luminance([13, 13, 13])  # the viewer's dark theme
    slowest = luminance(_viridis(np.array([0.0]))[0])
    assert (slowest + 0.05) / (background + 0.05) > 2.0
    c = _viridis(np.array([0.0, 0.5, 1.0, 2.0]))
    assert (c[2] == c[3]).all() and not (c[0] == c[1]).all()  # clipped above the scale only


def test_units_read_as_written():
    assert [units_text(u) for u in ("J m-1", "m s-1", "1", "s", "kg m-3")] == \
        ["J/m", "m/s", "", "s", "kg/m3"]
    assert panel_name("kinetic_energy") == "kinetic energy (J/m)"
    # The report's model has units of its own; times are seconds in every model.
    assert panel_name("kinetic_energy", si=False) == "kinetic energy (model units)"
    assert panel_name("dt", si=False) == "time step (s)"


def test_a_swept_case_is_named_in_words_and_its_application_id_is_kept_as_given():
    case = get_scene("dam").build(get_model("paper"), 3.53553e-07, n_particles=200)
    coords = dict(scenario="dam", viscosity=3.53553e-07, model="paper", scenario_n_particles=200)
    assert recording.case_title(case, coords) == \
        "dam · μ = 3.54e-07 (model units) · paper · scenario_n_particles=200"
    app = recording.application_id(case, coords)
    assert app == "sphsweep dam mu 3_53553e-07 paper scenario_n_particles 200"
    # Rerun rewrites an id with other characters and appends a hash (test_dam_view_is_fitted_and_named
    # reads one back unchanged); close viscosities stay apart.
    other = recording.application_id(case, dict(coords, viscosity=3.53554e-07))
    assert other != app
