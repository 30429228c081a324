"""Interruption and resume, reproducibility."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import xarray as xr

from tests.pipeline.test_sweep import ROOT, sphsweep

# Three cases of a few seconds each, so one can be interrupted in the middle.
SLOW = ["+scenario=dam", "viscosity=0.25,1.0,2.5", "scenario.n_particles=300", "scenario.duration=2.5",
        "scenario.output_every=0.1", "recording=true"]


def case_dirs(d):
    return sorted(p for p in (d / "dam").iterdir()) if (d / "dam").exists() else []


import pytest


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_interrupted_sweep_resumes_and_loses_nothing(tmp_path, sig):
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    cmd = [sys.executable, "-m", "sphsweep", *SLOW, f"hydra.sweep.dir={tmp_path}", "-m"]
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)
    deadline = time.time() + 300
    # Wait until the first case is complete and the second has started, then kill the sweep.
    while time.time() < deadline:
        dirs = case_dirs(tmp_path)
        done = [p for p in dirs if (p / "diagnostics.nc").exists()]
        if len(done) == 1 and len(dirs) >= 2 and any(p.glob(".particles.rrd.tmp-*") for p in dirs):
            break
        time.sleep(0.05)
    else:
        raise AssertionError("the sweep never reached its second case")
    os.killpg(proc.pid, sig)
    proc.communicate(timeout=60)
    assert proc.returncode != 0
    dirs = case_dirs(tmp_path)
    first = [p for p in dirs if (p / "diagnostics.nc").exists()]
    assert len(first) == 1
    stamp = (first[0] / "diagnostics.nc").stat().st_mtime_ns
    # The interrupted case left nothing that looks complete: only dot-named temporaries.
    for p in dirs:
        if p not in first:
            assert not (p / "diagnostics.nc").exists() and not (p / "particles.rrd").exists()
    assert not (tmp_path / "sweep.nc").exists()

    r = sphsweep(*SLOW, f"hydra.sweep.dir={tmp_path}", "-m")
    assert r.returncode == 0, r.stderr[-3000:]
    assert r.stdout.count("completed") >= 3
    assert (first[0] / "diagnostics.nc").stat().st_mtime_ns == stamp  # skipped, not rerun
    log = (first[0] / "main.log").read_text()
    assert "skipped" in log
    ds = xr.open_dataset(tmp_path / "sweep.nc")
    assert (ds["status"].values == "completed").all() and ds.sizes["viscosity"] == 3
    assert ds.attrs["n_cases"] == 3  # each case exactly once
    for p in case_dirs(tmp_path):
        assert not list(p.glob(".*.tmp-*"))  # stale temporaries were cleaned
        assert (p / "particles.rrd").exists()


def test_same_config_gives_bit_identical_diagnostics(tmp_path):
    runs = []
    for k in range(2):
        out = tmp_path / f"run{k}"
        r = sphsweep("+scenario=single_stream", "scenario.n_particles=150", "scenario.duration=1.0",
                     "threads=1", "recording=false", f"hydra.run.dir={out}")
        assert r.returncode == 0, r.stderr[-2000:]
        runs.append(xr.open_dataset(out / "diagnostics.nc").load())
    a, b = runs
    for name in a.data_vars:
        if name == "wall_time":
            continue
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    assert a.attrs["git_revision"] == b.attrs["git_revision"]
    assert "numba" in a.attrs["versions"]
