"""The real command in a subprocess on tiny configurations, and what it wrote."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from sphsweep.io.recording import particle_frames

ROOT = Path(__file__).resolve().parents[2]
# Tiny cases: 120 particles, a short run, a few outputs; a few seconds each.
TINY = ["scenario.n_particles=120", "scenario.duration=0.8", "scenario.output_every=0.1",
        "snapshots=2"]


def case_dir(sweep_dir: Path, scene: str, viscosity: str) -> Path:
    """The one case folder of scene at viscosity (Hydra names it after every override)."""
    found = [p for p in (sweep_dir / scene).iterdir() if f"viscosity={viscosity}" in p.name.split(",")]
    assert len(found) == 1, found
    return found[0]


def sphsweep(*args, cwd=ROOT, check=False, timeout=600):
    env = dict(os.environ, HYDRA_FULL_ERROR="0", NUMBA_NUM_THREADS="1")
    return subprocess.run([sys.executable, "-m", "sphsweep", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout, env=env, check=check)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    """A 2 × 2 multirun (dam, single_stream × two viscosities) with the basic launcher."""
    d = tmp_path_factory.mktemp("sweep")
    r = sphsweep("+scenario=dam,single_stream", "viscosity=0.25,2.5", *TINY,
                 f"hydra.sweep.dir={d}", "-m")
    assert r.returncode == 0, r.stderr[-3000:]
    return d, r


def test_no_scenario_is_one_line_and_lists_them():
    r = sphsweep()
    assert r.returncode == 2
    lines = [line for line in r.stderr.strip().splitlines() if line]
    assert len(lines) == 1, r.stderr
    for name in ("dam", "single_stream", "multi_stream"):
        assert name in lines[0]
    assert "Traceback" not in r.stderr + r.stdout


def test_case_files_and_units(sweep):
    d, _ = sweep
    case = case_dir(d, "dam", "0.25")
    assert {p.name for p in case.iterdir()} >= {"diagnostics.nc", "particles.rrd", ".hydra"}
    assert (case / ".hydra" / "config.yaml").exists()
    ds = xr.open_dataset(case / "diagnostics.nc")
    expected = {"kinetic_energy": "J m-1", "potential_energy": "J m-1", "front_position": "m",
                "front_z_over_a": "1", "column_height": "m", "density_mean": "kg m-3",
                "density_min": "kg m-3", "density_max": "kg m-3", "density_error_max": "1",
                "max_speed": "m s-1", "dt": "s", "n_active": "1", "mean_neighbours": "1",
                "wall_time": "s"}
    for name, units in expected.items():
        assert ds[name].attrs["units"] == units, name
        assert ds[name].attrs["long_name"]
    assert ds["time"].attrs["units"] == "s"
    # Outputs on the exact grid k · every (every = 0.1 √(L/g)).
    every = 0.1 * np.sqrt(1.0 / 9.81)
    np.testing.assert_allclose(ds["time"].values, every * np.arange(ds.sizes["time"]), rtol=1e-12)
    assert ds.attrs["status"] == "completed"
    assert "viscosity: 0.25" in ds.attrs["config"]
    assert json.loads(ds.attrs["versions"])["numba"]
    # The stream has no front diagnostics: it does not compute what it does not need.
    st = xr.open_dataset(case_dir(d, "single_stream", "0.25") / "diagnostics.nc")
    assert "front_position" not in st and "pool_height" in st


def test_viscosities_differ(sweep):
    d, _ = sweep
    ke = [xr.open_dataset(case_dir(d, "dam", v) / "diagnostics.nc")["kinetic_energy"].values
          for v in ("0.25", "2.5")]
    # Ten times the viscosity must show in the energy, not at round-off: 1 % of the peak.
    assert np.abs(ke[0] - ke[1]).max() > 0.01 * max(ke[0].max(), ke[1].max())


def test_recording_holds_every_frame_and_particle(sweep):
    d, _ = sweep
    ds = xr.open_dataset(case_dir(d, "dam", "0.25") / "diagnostics.nc")
    frames = particle_frames(case_dir(d, "dam", "0.25") / "particles.rrd")
    assert [f for f, _ in frames] == list(range(ds.sizes["time"]))
    assert {n for _, n in frames} == {int(ds["n_active"].values[0])}
    # The stream's particle count grows as it pours, frame by frame as in the diagnostics.
    sd = xr.open_dataset(case_dir(d, "single_stream", "0.25") / "diagnostics.nc")
    sf = particle_frames(case_dir(d, "single_stream", "0.25") / "particles.rrd")
    assert [n for _, n in sf] == [int(v) for v in sd["n_active"].values]
    ids = set()
    from rerun.chunk import RrdReader

    for v in ("0.25", "2.5"):
        ids |= {r.recording_id for r in RrdReader(str(case_dir(d, "dam", v) / "particles.rrd")).recordings()}
    assert len(ids) == 2


def test_sweep_dataset(sweep):
    d, r = sweep
    ds = xr.open_dataset(d / "sweep.nc")
    # One model: a scalar coordinate, not a dimension of length 1 (io/dataset.gather).
    assert list(ds["status"].dims) == ["scenario", "viscosity"] and ds["model"].item() == "wcsph"
    assert sorted(ds["scenario"].values.tolist()) == ["dam", "single_stream"]  # not truncated
    assert ds["viscosity"].values.tolist() == [0.25, 2.5]
    assert (ds["status"].values == "completed").all()
    assert ds["kinetic_energy"].dims == ("scenario", "viscosity", "time")
    # Two of the three Fig. 1 scenes: their rows in snapshots.png, no fig1_snapshots.png
    # (tests/unit/test_plots.py checks what each figure holds).
    for name in ("snapshots.png", "kinetic_energy.png", "density_error.png", "dam_front.png"):
        assert (d / name).stat().st_size > 10_000
    assert not (d / "fig1_snapshots.png").exists()
    # Where the stream's nozzle is, for the figures to draw it: scenes/streams.py's default, in m.
    noz = ds
    np.testing.assert_allclose(noz["nozzle_x"].sel(scenario="single_stream").values, [[0.3], [0.3]])
    np.testing.assert_allclose(noz["nozzle_y"].sel(scenario="single_stream").values, [[0.6], [0.6]])
    assert np.isnan(noz["nozzle_x"].sel(scenario="dam").values).all()
    assert "completed" in r.stdout and "final KE" in r.stdout


def test_gather_standalone_matches(sweep, tmp_path):
    d, _ = sweep
    before = xr.open_dataset(d / "sweep.nc").load()
    r = subprocess.run([sys.executable, "-m", "sphsweep.analysis.gather", str(d)], capture_output=True,
                       text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    after = xr.open_dataset(d / "sweep.nc").load()
    xr.testing.assert_identical(before, after)


def test_failing_case_is_recorded_and_others_complete(tmp_path):
    r = sphsweep("+scenario=dam", "viscosity=0.25,2.5", "inject_fault=none,raise", *TINY,
                 f"hydra.sweep.dir={tmp_path}", "-m")
    assert r.returncode != 0
    assert "did not complete" in r.stderr and "inject_fault=raise" in r.stderr
    ds = xr.open_dataset(tmp_path / "sweep.nc")
    status = ds["status"]
    assert (status.sel(inject_fault="none").values == "completed").all()
    assert (status.sel(inject_fault="raise").values == "failed").all()
    assert "deliberate failure" in str(ds["reason"].sel(inject_fault="raise").values)


def test_notebook_runs_on_the_sweep(sweep, tmp_path, monkeypatch):
    """The notebook, started in notebooks/ as Jupyter does, finds ../outputs/fig1/sweep.nc by itself
    and draws its figures inline: kinetic energy and density error, the dam's front, the Fig. 1
    grid (three PNG outputs)."""
    import shutil

    import nbclient
    import nbformat

    d, _ = sweep
    (tmp_path / "outputs" / "fig1").mkdir(parents=True)
    shutil.copy(d / "sweep.nc", tmp_path / "outputs" / "fig1" / "sweep.nc")
    (tmp_path / "notebooks").mkdir()
    monkeypatch.delenv("SWEEP_NC", raising=False)
    nb = nbformat.read(ROOT / "notebooks" / "compare_sweep.ipynb", as_version=4)
    client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path / "notebooks")}})
    client.execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    text = "".join(o.get("text", "") for o in outputs)
    assert "../outputs/fig1/sweep.nc" in text and "front samples:" in text
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) == 3, [o.get("output_type") for o in outputs]


def test_joblib_launcher_gives_the_same_results(sweep, tmp_path):
    d, _ = sweep
    r = sphsweep("+scenario=dam,single_stream", "viscosity=0.25,2.5", *TINY,
                 f"hydra.sweep.dir={tmp_path}", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2",
                 "-m")
    assert r.returncode == 0, r.stderr[-3000:]
    a = xr.open_dataset(d / "sweep.nc")
    b = xr.open_dataset(tmp_path / "sweep.nc")
    # Same config, one thread per case: bit-identical physics; only wall times differ.
    for name in ("kinetic_energy", "front_position", "density_max", "n_active", "particle_x"):
        xr.testing.assert_equal(a[name], b[name])


def test_submitit_local_launcher_gives_the_same_results(sweep, tmp_path):
    d, _ = sweep
    r = sphsweep("+scenario=dam,single_stream", "viscosity=0.25,2.5", *TINY,
                 f"hydra.sweep.dir={tmp_path}", "hydra/launcher=submitit_local",
                 "hydra.launcher.timeout_min=10", "-m")
    assert r.returncode == 0, r.stderr[-3000:]
    a = xr.open_dataset(d / "sweep.nc")
    b = xr.open_dataset(tmp_path / "sweep.nc")
    for name in ("kinetic_energy", "front_position", "density_max", "n_active", "particle_x"):
        xr.testing.assert_equal(a[name], b[name])


def test_single_run_without_recording(tmp_path):
    r = sphsweep("+scenario=multi_stream", "recording=false", *TINY, f"hydra.run.dir={tmp_path}")
    assert r.returncode == 0, r.stderr[-3000:]
    assert (tmp_path / "diagnostics.nc").exists()
    assert not list(tmp_path.glob("*.rrd*"))
    ds = xr.open_dataset(tmp_path / "diagnostics.nc")
    assert ds.attrs["status"] == "completed" and ds["n_active"].values[-1] > 0
