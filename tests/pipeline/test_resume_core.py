"""Resume skips a case only when both its config and the core that ran it are the same."""

import numpy as np
import xarray as xr

from sphsweep.app.run import previous_result
from sphsweep.core.jit import source_hash as core_source


def write(path, core):
    ds = xr.Dataset({"kinetic_energy": ("time", np.array([1.0, 0.5]))}, coords={"time": [0.0, 1.0]})
    ds.attrs.update(status="completed", reason="", config="scenario:\n  name: dam\n", core_source=core,
                    t_end_reached=1.0, steps=10, wall_s=0.1)
    ds.to_netcdf(path / "diagnostics.nc")


def test_same_config_same_core_is_skipped(tmp_path):
    write(tmp_path, core_source())
    done = previous_result(tmp_path, "scenario:\n  name: dam\n", "dam")
    assert done is not None and done.status == "completed" and done.kinetic_energy == 0.5


def test_same_config_other_core_is_rerun(tmp_path):
    write(tmp_path, "0" * 16)
    assert previous_result(tmp_path, "scenario:\n  name: dam\n", "dam") is None


def test_other_config_is_rerun(tmp_path):
    write(tmp_path, core_source())
    assert previous_result(tmp_path, "scenario:\n  name: single_stream\n", "dam") is None
