"""The accuracy-ladder driver on a tiny ladder: its files, and their numbers against the cases'."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr


# 84 s of the default run's ~9.5 min on 2 cores with a cold numba cache (the driver's
# subprocesses compile their own solver), the slowest default test: behind `slow` since the
# default run neared its 10 minutes (`make test-slow`; make accuracy runs the driver in full).
@pytest.mark.slow
def test_accuracy_driver_quick(tmp_path):
    out = tmp_path / "acc"
    r = subprocess.run([sys.executable, "-m", "sphsweep.bench.accuracy", "--quick",
                        "--scenes", "hydrostatic,poiseuille", "--models", "wcsph", "--out", str(out)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    assert (out / "accuracy.md").read_text().count("| hydrostatic |") >= 2
    assert (out / "hydrostatic" / "validation_hydrostatic.png").stat().st_size > 0
    assert (out / "poiseuille" / "validation_poiseuille.png").stat().st_size > 0
    with xr.open_dataset(out / "accuracy.nc") as ds:
        ds = ds.load()
    assert list(ds["scene"].values) == ["hydrostatic", "poiseuille"]
    for scene, name in (("hydrostatic", "hydrostatic_error_max"), ("poiseuille", "profile_error_steady")):
        c = ds.sel(scene=scene, model="wcsph")
        assert list(c["status"].values[:2]) == ["completed", "completed"]
        # Each error is the case's own summary attribute, at the case's own spacing.
        for path in (out / scene).rglob("diagnostics.nc"):
            with xr.open_dataset(path) as f:
                n = json.loads(f.attrs["sweep_coords"])["scenario_n_particles"]
                k = [100, 400].index(n)
                assert float(c["error"].sel(level=k)) == f.attrs[name]
                assert float(c["spacing"].sel(level=k)) == f.attrs["info_dx"]
        e, dx = c["error"].values[:2], c["spacing"].values[:2]
        assert np.all(e > 0) and dx[0] == 2 * dx[1]
        # The order is the slope of log error against log spacing.
        assert abs(float(c["order"]) - math.log(e[0] / e[1]) / math.log(2.0)) < 1e-9


def test_accuracy_driver_refuses_unknown_scene(tmp_path):
    r = subprocess.run([sys.executable, "-m", "sphsweep.bench.accuracy", "--scenes", "dam",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    assert "--scenes='dam' is not allowed; allowed:" in r.stderr
