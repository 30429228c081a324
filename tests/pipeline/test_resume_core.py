"""Resume reuses a case only when its result key (resolved config, package sources, versions)
matches and its files are whole; a damaged previous result is run again, never an exception."""

import hashlib
from dataclasses import replace

import numpy as np
import xarray as xr

from sphsweep.app.provenance import result_key, sources_hash
from sphsweep.app.run import previous_result

RESOLVED = dict(scenario="dam", scene_params={"n_particles": 120}, model={"name": "wcsph"}, viscosity=0.25)


def write(path, key, **extra):
    ds = xr.Dataset({"kinetic_energy": ("time", np.array([1.0, 0.5]))}, coords={"time": [0.0, 1.0]})
    ds.attrs.update(status="completed", reason="", result_key=key, t_end_reached=1.0, steps=10,
                    wall_s=0.1, **extra)
    ds.to_netcdf(path / "diagnostics.nc")


def test_same_key_is_skipped(tmp_path):
    write(tmp_path, result_key(RESOLVED))
    done = previous_result(tmp_path, result_key(RESOLVED), "dam", recording=False)
    assert done is not None and done.status == "completed" and done.kinetic_energy == 0.5


def test_any_change_of_the_resolved_config_changes_the_key():
    key = result_key(RESOLVED)
    assert result_key(dict(RESOLVED, viscosity=2.5)) != key
    assert result_key(dict(RESOLVED, model={"name": "wcsph", "safety": 0.5})) != key
    assert result_key(dict(RESOLVED)) == key
    assert len(sources_hash()) == 16


def test_other_key_is_rerun(tmp_path):
    write(tmp_path, "0" * 32)
    assert previous_result(tmp_path, result_key(RESOLVED), "dam", recording=False) is None


def test_recording_must_be_there_and_whole(tmp_path):
    rrd = tmp_path / "particles.rrd"
    rrd.write_bytes(b"x" * 1000)
    digest = hashlib.sha256(rrd.read_bytes()).hexdigest()
    write(tmp_path, "k", recording_bytes=1000, recording_sha256=digest)
    assert previous_result(tmp_path, "k", "dam", recording=True) is not None
    rrd.write_bytes(b"y" * 1000)  # same size, other bytes
    assert previous_result(tmp_path, "k", "dam", recording=True) is None
    rrd.unlink()
    assert previous_result(tmp_path, "k", "dam", recording=True) is None


def test_damaged_attributes_mean_rerun_not_an_exception(tmp_path):
    # ebc35c3 raised AttributeError out of the resume check on every re-run.
    write(tmp_path, "k", recording_bytes="not a number", recording_sha256="")
    assert previous_result(tmp_path, "k", "dam", recording=True) is None
    (tmp_path / "diagnostics.nc").write_bytes(b"garbage")
    assert previous_result(tmp_path, "k", "dam", recording=False) is None


def test_sources_hash_covers_scenes_diagnostics_and_io_not_only_the_core(tmp_path):
    # ebc35c3 keyed a finished case by the core's sources alone: an edit of a scene or of the
    # diagnostics reused the old results.
    import shutil

    from sphsweep.app.provenance import PACKAGE

    copy = tmp_path / "sphsweep"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    assert sources_hash(copy) == sources_hash()
    for rel in ("scenes/dam.py", "diagnostics.py", "io/dataset.py", "data/martin_moyce_1952_front.csv"):
        f = copy / rel
        original = f.read_bytes()
        f.write_bytes(original + b"\n")
        sources_hash.cache_clear()
        assert sources_hash(copy) != sources_hash(), rel
        f.write_bytes(original)
        sources_hash.cache_clear()
    assert sources_hash(copy) == sources_hash()
