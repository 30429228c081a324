"""The work-precision driver on a tiny ladder: the files it writes and their numbers."""

import json
import math
import subprocess
import sys

import numpy as np
import xarray as xr


def test_work_precision_quick(tmp_path):
    out = tmp_path / "bench"
    r = subprocess.run([sys.executable, "-m", "sphsweep.bench.work_precision", "--quick", "--out", str(out)],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    for name in ("work_precision.nc", "work_precision.md", "work_precision.png", "scaling.png"):
        assert (out / name).stat().st_size > 0, name
    with xr.open_dataset(out / "work_precision.nc") as ds:
        ds = ds.load()
    assert list(ds["scene"].values) == ["taylor_green"]
    assert set(ds["solver"].values) == {"wcsph", "paper"}
    assert list(ds["level"].values) == [100, 400]
    c = ds.sel(scene="taylor_green")
    assert np.all(c["status"].values == "completed")
    # Each entry is its case's own record: error and stepping time from diagnostics.nc.
    for path in (out / "sweep").rglob("diagnostics.nc"):
        with xr.open_dataset(path) as f:
            coords = json.loads(f.attrs["sweep_coords"])
            d = c.sel(solver=coords["solver"], level=coords["scenario_n_particles"])
            assert float(d["error"]) == f.attrs["ke_decay_rate_error"]
            assert float(d["wall_time"]) == f.attrs["stepping_wall_s"]
            assert float(d["particle_steps_per_s"]) == f.attrs["particle_steps"] / f.attrs["stepping_wall_s"]
    # The Pareto front: no point on it is beaten in both wall time and error by another.
    w, e, on = c["wall_time"].values.ravel(), c["error"].values.ravel(), c["pareto"].values.ravel()
    assert on.sum() >= 1
    for i in np.flatnonzero(on):
        assert not np.any((w <= w[i]) & (e <= e[i]) & ((w < w[i]) | (e < e[i])))
    for i in np.flatnonzero(on == 0):
        assert np.any((w <= w[i]) & (e <= e[i]) & ((w < w[i]) | (e < e[i])))
    # Scaling and the naive yardstick, in the same run.
    assert list(ds["size"].values) == [512, 2048]
    assert np.all(ds["scaling_ns_per_particle_step"].values > 0)
    assert ds["naive_particle_steps_per_s"].size == 1
    ratio = ds["scaling_particle_steps_per_s"].values / (
        float(ds["naive_particle_steps_per_s"][0]) * 512 / ds["size"].values)
    np.testing.assert_allclose(ds["scaling_speedup_vs_naive"].values, ratio, rtol=1e-12)
    assert math.isfinite(float(c["speedup_vs_naive"].max()))
