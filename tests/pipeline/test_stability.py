"""The stability experiment end to end on a 2 × 2 grid: the map holds what the cases say, a cell
far past the step limit is classified diverged with a reason and a time, and exit codes follow
expect_divergence (diverged cases are results; a failed case still fails the sweep)."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from .test_sweep import ROOT, sphsweep

# wcsph dam, 120 particles, 0.3 √(L/g) (about 75 steps at safety 1): a few seconds in all. Safety 8
# is 32 × PySPH's CFL step (wcsph's CFL number is four times PySPH's).
GRID = ["+experiment=stability", "+scenario=dam", "model.safety=1,8", "viscosity=0,10",
        "model.c0_factor=10", "scenario.n_particles=120", "scenario.duration=0.3",
        "scenario.output_every=0.1", "progress=false"]


@pytest.fixture(scope="module")
def stress(tmp_path_factory):
    d = tmp_path_factory.mktemp("stress")
    r = sphsweep(*GRID, f"hydra.sweep.dir={d}")
    return d, r


def cases(d: Path):
    """(attrs, coords) of every case under d."""
    out = []
    for p in sorted(d.rglob("diagnostics.nc")):
        with xr.open_dataset(p) as ds:
            out.append((dict(ds.attrs), json.loads(ds.attrs["sweep_coords"]), ds["dt"].values[0],
                        float(ds["density_max"].values[0])))
    return out


def test_divergence_is_a_result_and_the_sweep_exits_0(stress):
    d, r = stress
    assert r.returncode == 0, r.stderr[-3000:]
    assert "2 case(s) diverged (results of this sweep" in r.stdout
    assert "did not complete" not in r.stderr
    assert (d / "stability_dam_wcsph.png").stat().st_size > 10_000


def test_map_matches_every_case(stress):
    d, _ = stress
    m = xr.open_dataset(d / "stability_map.nc")
    assert list(m["status_class"].dims) == ["scenario", "viscosity", "model", "model_safety"]
    found = cases(d)
    assert len(found) == 4
    for attrs, cc, dt0, rho_max0 in found:
        cell = m.sel(scenario=cc["scenario"], viscosity=cc["viscosity"], model=cc["model"],
                     model_safety=cc["model_safety"])
        expected = {"completed": 0, "diverged": 1}[attrs["status"]]
        assert int(cell["status_class"]) == expected
        if attrs["status"] == "diverged":
            assert str(cell["reason"].values) == attrs["reason"]
            assert float(cell["t_diverged"]) == attrs["t_fail"]
            assert int(cell["reason_code"]) in range(1, 7)
        else:
            assert str(cell["reason"].values) == "" and np.isnan(float(cell["t_diverged"]))
        assert int(cell["steps"]) == attrs["steps"]
        # The predicted CFL limit is the solver's own first step: at rest (v = 0) the column's
        # accelerations are small, so dt(0) = safety · cfl · h / c, c the sound speed at the
        # column's largest (hydrostatic, ~0.5 %) compression: c0 (ρ/ρ0)³ (to round-off).
        c_over_c0 = (rho_max0 / 1000.0) ** 3
        assert dt0 == pytest.approx(cc["model_safety"] * float(cell["dt_cfl0"]) / c_over_c0, rel=1e-12)
        assert str(cell["limit_at_rest"].values) == "cfl"


def test_far_past_the_limit_diverges_with_a_reason_and_a_time(stress):
    d, _ = stress
    m = xr.open_dataset(d / "stability_map.nc")
    bad = m.sel(scenario="dam", model="wcsph", model_safety=8.0)
    assert (bad["status_class"].values == 1).all()
    for mu in (0.0, 10.0):
        cell = bad.sel(viscosity=mu)
        assert "compression" in str(cell["reason"].values) or "speed" in str(cell["reason"].values)
        # Stopped within a few steps (~75 make the run at safety 1), at a time inside the run.
        assert 0 < int(cell["steps"]) < 20
        assert 0.0 < float(cell["t_diverged_scaled"]) < 0.3
        # The linear analysis predicts it: the `verlet` edge at rest lies at 1.21 × wcsph's CFL
        # step (δ-SPH's gradient form, whose lagged gradients lower it from 1.34 with Molteni &
        # Colagrossi's term alone; μ = 10 Pa·s moves it by 0.4 %), so a step 8× wcsph's is 6.6×
        # the edge.
        assert float(cell["step_over_linear"]) == pytest.approx(8.0 / 1.21, rel=0.01)
        assert float(cell["predicted_stable"]) == 0.0
    good = m.sel(scenario="dam", model="wcsph", model_safety=1.0)
    assert (good["status_class"].values == 0).all()
    # Measured edge per column: stable up to 1, first divergence at 8.
    assert (m["safety_stable_max"].values == 1.0).all()
    assert (m["safety_diverged_min"].values == 8.0).all()
    # The predicted edge at rest, 1.21 × wcsph's CFL step (4.85 × PySPH's), and the flow's speed in
    # the CFL limit raises it by 1 + 1/c0_factor = 1.1.
    edge = m["safety_edge_rest"].sel(model_safety=1.0).values
    assert ((edge > 1.2) & (edge < 1.22)).all()
    np.testing.assert_allclose(m["safety_edge_flow"].sel(model_safety=1.0).values / edge, 1.1,
                               rtol=1e-9)
    assert "dam/wcsph: 2 stable, 2 diverged, 0 failed of 4" in m.attrs["summary"]


def test_standalone_command_rebuilds_the_same_map(stress, tmp_path):
    d, _ = stress
    copy = tmp_path / "copy"
    shutil.copytree(d, copy)
    (copy / "stability_map.nc").unlink()
    r = subprocess.run([sys.executable, "-m", "sphsweep.analysis.stability_maps", str(copy)], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    a = xr.open_dataset(d / "stability_map.nc").load()
    b = xr.open_dataset(copy / "stability_map.nc").load()
    xr.testing.assert_identical(a.drop_attrs(), b.drop_attrs())


def test_gather_exit_codes_follow_expect_divergence(stress, tmp_path):
    from sphsweep.analysis.gather import gather_and_report
    from sphsweep.io.dataset import write_atomic

    d, _ = stress
    copy = tmp_path / "copy"
    shutil.copytree(d, copy)
    # Read from the cases' own configs: the gather by hand behaves as the sweep's callback did.
    r = subprocess.run([sys.executable, "-m", "sphsweep.analysis.gather", str(copy)], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    # The same diverged cases in an ordinary sweep are failures of the sweep.
    assert gather_and_report(copy, expect_divergence=False) == 1
    # A case that failed with an exception fails a stability sweep too.
    victim = next(p for p in sorted(copy.rglob("diagnostics.nc")) if "model.safety=1," in str(p))
    ds = xr.open_dataset(victim).load()
    ds.attrs.update(status="failed", reason="RuntimeError: injected by the test")
    write_atomic(ds, victim)
    r = subprocess.run([sys.executable, "-m", "sphsweep.analysis.gather", str(copy)], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 1
    assert "1 case(s) did not complete" in r.stderr and "injected by the test" in r.stderr
    m = xr.open_dataset(copy / "stability_map.nc")
    assert int((m["status_class"] == 2).sum()) == 1


def test_bad_input_is_one_line(tmp_path):
    r = sphsweep("+scenario=dam", "expect_divergence=maybe", f"hydra.run.dir={tmp_path}")
    assert r.returncode == 2
    lines = [x for x in r.stderr.strip().splitlines() if x]
    assert len(lines) == 1 and "expect_divergence" in lines[0] and "maybe" in lines[0], r.stderr
    r = subprocess.run([sys.executable, "-m", "sphsweep.analysis.stability_maps", str(tmp_path / "nowhere")],
                       cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    lines = [x for x in r.stderr.strip().splitlines() if x]
    assert len(lines) == 1 and "sweep_dir=" in lines[0] and "allowed" in lines[0]
