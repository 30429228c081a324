"""The numbers can be trusted: a result is reused only when everything that made it is unchanged,
a sweep folder's sweep.nc holds exactly the sweep just run, every file of a finished case is
whole, exit codes say what happened, and concurrent launches do not harm each other.

Each test here failed on ebc35c3 (the commit before these fixes), for the reason in its comment.
"""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from tests.pipeline.test_sweep import ROOT, TINY, sphsweep


def cases(d: Path, scene: str = "dam") -> list[Path]:
    return sorted(p for p in (d / scene).iterdir() if p.is_dir()) if (d / scene).exists() else []


def attrs(case: Path) -> dict:
    with xr.open_dataset(case / "diagnostics.nc") as ds:
        return dict(ds.attrs)


# --- 3. resume is keyed by everything that determines the results --------------------------------

@pytest.mark.slow  # the copied package compiles its own numba cache (about 90 s); fast twin:
# test_resume_core.py::test_sources_hash_covers_scenes_diagnostics_and_io_not_only_the_core
def test_an_edited_scene_reruns_the_case(tmp_path):
    # ebc35c3 keyed a finished case by the core's sources only: after an edit of scenes/dam.py the
    # old results were "skipped" into the new sweep (162 particles where a fresh run has 81).
    copy = tmp_path / "src"
    shutil.copytree(ROOT / "sphsweep", copy / "sphsweep", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "conf", copy / "conf", ignore=shutil.ignore_patterns("__pycache__"))
    env = dict(os.environ, PYTHONPATH=str(copy), NUMBA_NUM_THREADS="1")
    out = tmp_path / "out"

    def run():
        return subprocess.run([sys.executable, "-m", "sphsweep", "+scenario=dam", *TINY, "recording=false",
                               f"hydra.run.dir={out}"], cwd=copy, env=env, capture_output=True,
                              text=True, timeout=600)

    r = run()
    assert r.returncode == 0, r.stderr[-2000:]
    before = attrs(out)
    r = run()
    assert "skipped" in r.stdout + r.stderr  # unchanged: reused
    dam = copy / "sphsweep" / "scenes" / "dam.py"
    # The column half as high: a scene edit that changes nothing of the core.
    text = dam.read_text().replace("H = dx * max(1, round(H / dx))", "H = dx * max(1, round(0.5 * H / dx))")
    assert text != dam.read_text()
    dam.write_text(text)
    r = run()
    assert r.returncode == 0 and "skipped" not in r.stdout + r.stderr, r.stderr[-2000:]
    after = attrs(out)
    assert after["result_key"] != before["result_key"]
    assert after["sources_hash"] != before["sources_hash"] and after["core_source"] == before["core_source"]
    assert after["info_n_fluid"] < before["info_n_fluid"]


# --- 4. the model that ran is recorded -----------------------------------------------------------

def test_cfg_job_and_every_diagnostics_file_carry_the_model(tmp_path):
    # ebc35c3: every model.* key was null in --cfg job, .hydra/config.yaml and diagnostics.nc.
    r = sphsweep("+scenario=dam", "--cfg", "job")
    assert r.returncode == 0, r.stderr
    import yaml

    model = yaml.safe_load(r.stdout)["model"]
    assert model["gravity"] == 9.81 and model["kernel"] == "wendland2d" and model["safety"] == 1.0
    assert None not in model.values(), [k for k, v in model.items() if v is None]
    r = sphsweep("+scenario=dam", "model=paper", "model.safety=0.5", *TINY, "recording=false",
                 f"hydra.run.dir={tmp_path}")
    assert r.returncode == 0, r.stderr[-2000:]
    a = attrs(tmp_path)
    resolved = json.loads(a["resolved"])
    assert resolved["model"]["name"] == "paper" and resolved["model"]["gas_k"] == 0.005
    assert resolved["model"]["safety"] == 0.5 and resolved["model"]["gravity"] == 0.00981
    assert resolved["scene_params"]["column_width"] == 0.25  # the scene's defaults, resolved too
    assert "gas_k: 0.005" in a["config"] and "gas_k: 0.005" in (tmp_path / ".hydra" / "config.yaml").read_text()


# --- 5. a sweep folder holds exactly the sweep just run ------------------------------------------

def test_second_sweep_into_the_same_folder_gathers_only_itself(tmp_path):
    # ebc35c3: sweep.nc of the second sweep still held the first one's viscosity 2.5.
    r = sphsweep("+scenario=dam", "viscosity=0.25,2.5", *TINY, "recording=false", f"hydra.sweep.dir={tmp_path}", "-m")
    assert r.returncode == 0, r.stderr[-2000:]
    r = sphsweep("+scenario=dam", "viscosity=0.25,1.0", *TINY, "recording=false", "overwrite=true",
                 "progress=false", f"hydra.sweep.dir={tmp_path}", "-m")
    assert r.returncode == 0, r.stderr[-2000:]
    ds = xr.open_dataset(tmp_path / "sweep.nc")
    assert list(ds["viscosity"].values) == [0.25, 1.0]
    # Run switches name nothing: overwrite=true and progress=false made no new folder and no
    # coordinate (ebc35c3: `overwrite: ['', 1]`).
    assert len(cases(tmp_path)) == 3
    assert not {"overwrite", "progress"} & set(ds.coords)
    assert all("overwrite" not in p.name and "progress" not in p.name for p in cases(tmp_path))


def test_equal_values_are_one_case_and_list_values_gather(tmp_path):
    # ebc35c3: viscosity=1,1.0 failed the gather ("Cannot unstack MultiIndex containing
    # duplicates") and exited 0; list-valued keys were dropped from the coordinates.
    r = sphsweep("+scenario=dam", "viscosity=1,1.0", *TINY, "recording=false", f"hydra.sweep.dir={tmp_path}", "-m")
    assert r.returncode == 0, r.stderr[-2000:]
    ds = xr.open_dataset(tmp_path / "sweep.nc")
    assert list(ds["viscosity"].values) == [1.0] and len(cases(tmp_path)) == 1
    d2 = tmp_path / "lists"
    r = sphsweep("+scenario=multi_stream", "scenario.nozzle_x=[0.2,0.5,0.8],[0.3,0.5,0.7]", *TINY,
                 "recording=false", f"hydra.sweep.dir={d2}", "-m")
    assert r.returncode == 0, r.stderr[-2000:]
    ds = xr.open_dataset(d2 / "sweep.nc")
    assert sorted(ds["scenario_nozzle_x"].values) == ["[0.2,0.5,0.8]", "[0.3,0.5,0.7]"]
    assert (ds["status"].values == "completed").all()


def test_a_gather_that_fails_exits_non_zero_and_leaves_no_sweep_nc(tmp_path):
    # ebc35c3: Hydra turned a failing gather into a warning, exit 0, the old sweep.nc kept.
    r = sphsweep("+scenario=dam", "viscosity=0.25", *TINY, "recording=false", f"hydra.sweep.dir={tmp_path}", "-m")
    assert r.returncode == 0 and (tmp_path / "sweep.nc").is_file()
    # The next sweep's sweep.nc cannot be written (a folder is in its way).
    (tmp_path / "sweep.nc").unlink()
    (tmp_path / "sweep.nc").mkdir()
    r = sphsweep("+scenario=dam", "viscosity=0.25", *TINY, "recording=false", f"hydra.sweep.dir={tmp_path}", "-m")
    assert r.returncode == 2
    lines = [line for line in r.stderr.splitlines() if "sphsweep.analysis.gather: error" in line]
    assert len(lines) == 1 and "could not gather" in lines[0], r.stderr[-2000:]
    assert "Traceback" not in r.stderr and not (tmp_path / "sweep.nc").is_file()


def test_colliding_case_folders_are_refused_not_overwritten(tmp_path):
    # ebc35c3: with hydra.sweep.subdir=. the second case silently overwrote the first.
    r = sphsweep("+scenario=dam", "viscosity=0.25,2.5", *TINY, "recording=false", "hydra.sweep.subdir=.",
                 f"hydra.sweep.dir={tmp_path}", "-m")
    assert r.returncode == 1
    assert "CaseCollision" in r.stderr and "hydra.sweep.subdir" in r.stderr
    kept = json.loads(attrs(tmp_path)["resolved"])
    assert kept["viscosity"] == 0.25  # the first case's result, untouched
    ds = xr.open_dataset(tmp_path / "sweep.nc")
    assert ds["status"].sel(viscosity=0.25).item() == "completed"
    assert ds["status"].sel(viscosity=2.5).item() == "failed"


# --- 6. every artefact of a finished case is checked --------------------------------------------

def test_a_recording_cut_short_fails_the_case(tmp_path):
    # ebc35c3: under a file-size limit particles.rrd was truncated, renamed into place and the case
    # reported completed. bash's ulimit -f counts 1024-byte blocks: the recording of this case
    # (500 particles x 41 frames) is about 300 kB, its diagnostics about 60 kB.
    cmd = " ".join([sys.executable, "-m", "sphsweep", "+scenario=dam", "scenario.duration=2",
                    "scenario.output_every=0.05", "snapshots=1", "progress=false", f"hydra.run.dir={tmp_path}"])
    env = dict(os.environ, NUMBA_NUM_THREADS="1", HYDRA_FULL_ERROR="0")
    # The same case for one output first, without the limit: numba's cache files (often over
    # 150 kB) must be written before the limit applies, or the case fails compiling, not recording.
    warm = cmd.replace("scenario.duration=2", "scenario.duration=0.05") + "_warm"
    subprocess.run(["bash", "-c", warm], cwd=ROOT, env=env, capture_output=True, timeout=600, check=True)
    r = subprocess.run(["bash", "-c", f"ulimit -f 150; {cmd}"], cwd=ROOT, env=env, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 1, r.stderr[-2000:]
    assert not (tmp_path / "particles.rrd").exists()
    a = attrs(tmp_path)
    # Python's write of the encoded recording fails (EFBIG: Python ignores SIGXFSZ). Until 1c09bf7
    # Rerun's file sink wrote it, which stopped with no error and, 1 run in 4, hung in flush.
    assert a["status"] == "failed" and "WriteError: particles.rrd" in a["reason"], a["reason"]


def test_resume_checks_the_recording_and_recording_false_leaves_none(tmp_path):
    def run(*extra):
        r = sphsweep("+scenario=dam", *TINY, *extra, f"hydra.run.dir={tmp_path}")
        assert r.returncode == 0, r.stderr[-2000:]
        return r

    run()
    rrd = tmp_path / "particles.rrd"
    assert "skipped" in run().stdout
    # A recording deleted or truncated after the case ended: the case runs again (ebc35c3 skipped
    # it forever).
    rrd.unlink()
    assert "skipped" not in run().stdout and rrd.is_file()
    with open(rrd, "r+b") as f:
        f.truncate(rrd.stat().st_size // 2)
    assert "skipped" not in run().stdout
    size = rrd.stat().st_size
    from sphsweep.io.recording import particle_frames

    assert len(particle_frames(rrd)) == attrs(tmp_path)["recording_frames"] and size > 0
    # The same folder with recording=false: no recording of the earlier config stays beside it.
    run("recording=false")
    assert not rrd.exists()


# --- 7. exit codes --------------------------------------------------------------------------------

def test_a_failing_single_run_exits_1(tmp_path):
    # ebc35c3: exit 0.
    r = sphsweep("+scenario=dam", *TINY, "recording=false", "inject_fault=raise", f"hydra.run.dir={tmp_path}")
    assert r.returncode == 1
    assert "the case failed" in r.stderr and attrs(tmp_path)["status"] == "failed"


@pytest.mark.parametrize("sig, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)], ids=["SIGTERM", "SIGINT"])
def test_joblib_sweep_interrupted_exits_128_plus_signal(tmp_path, sig, code):
    # ebc35c3: tracebacks and exit 1 (SIGTERM) or -2 (SIGINT) under the joblib launcher.
    env = dict(os.environ, NUMBA_NUM_THREADS="1", HYDRA_FULL_ERROR="0")
    # Cases long enough to be running when the signal comes (300 particles for 6 √(L/g) ended within
    # the second below once the default step doubled, and the signal met the gather instead).
    cmd = [sys.executable, "-m", "sphsweep", "+scenario=dam", "viscosity=0.25,2.5", "scenario.n_particles=1000",
           "scenario.duration=30", "recording=false", "progress=false", "hydra/launcher=joblib",
           "hydra.launcher.n_jobs=2", f"hydra.sweep.dir={tmp_path}", "-m"]
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    deadline = time.time() + 300
    while time.time() < deadline and len(list(tmp_path.glob(".sweeps/*/job-*.json"))) < 2:
        time.sleep(0.1)
    time.sleep(1.0)
    os.killpg(proc.pid, sig)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == code, err[-3000:]
    assert "Traceback" not in err, err[-3000:]
    assert "left unfinished" in err


# --- 8. concurrent launches -----------------------------------------------------------------------

def test_two_sweeps_started_together_on_one_folder(tmp_path):
    # ebc35c3: one died (FileNotFoundError in Recording.close): the other's clean-up deleted its
    # live temporary.
    env = dict(os.environ, NUMBA_NUM_THREADS="1", HYDRA_FULL_ERROR="0")
    cmd = [sys.executable, "-m", "sphsweep", "+scenario=dam", "viscosity=0.25,2.5", *TINY,
           f"hydra.sweep.dir={tmp_path}", "-m"]
    procs = [subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True) for _ in range(2)]
    outs = [p.communicate(timeout=600) for p in procs]
    for p, (out, err) in zip(procs, outs):
        assert p.returncode == 0, err[-3000:]
    # Each case ran once (the other sweep waited for its lock, then reused it), and is whole.
    skipped = sum((out + err).count("skipped") for out, err in outs)
    assert skipped == 2, [err[-1500:] for _, err in outs]
    ds = xr.open_dataset(tmp_path / "sweep.nc")
    assert (ds["status"].values == "completed").all() and ds.sizes["viscosity"] == 2
    from sphsweep.io.recording import particle_frames

    for case in cases(tmp_path):
        assert len(particle_frames(case / "particles.rrd")) == attrs(case)["recording_frames"]
        assert not list(case.glob(".*.tmp-*"))


def test_a_gather_killed_midway_leaves_nothing_the_next_one_keeps(tmp_path):
    # ebc35c3: kill -9 during the gather left .sweep.nc.tmp-* behind for good.
    r = sphsweep("+scenario=dam", "viscosity=0.25", *TINY, "recording=false", f"hydra.sweep.dir={tmp_path}", "-m")
    assert r.returncode == 0
    stale = tmp_path / ".sweep.nc.tmp-999999"
    stale.write_bytes(b"half a file")
    r = subprocess.run([sys.executable, "-m", "sphsweep.analysis.gather", str(tmp_path)], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert not stale.exists() and (tmp_path / "sweep.nc").is_file()
