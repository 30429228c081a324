"""CF conventions of diagnostics.nc and sweep.nc: cf_xarray always, cfchecker 4.1 where it can run.

cfchecker needs libudunits2: the cf-units wheel of the test extra brings one (tests/pipeline/cfcheck.py
says how it is found), so on a machine set up by `make test` it always runs; without the wheel or
a system UDUNITS-2 the cfchecker tests are skipped with the reason.
"""

import json
import re
from dataclasses import fields

import cf_xarray  # noqa: F401 - registers the .cf accessor
import numpy as np
import pytest
import xarray as xr

from sphsweep.core.models import Model
from sphsweep.io import dataset
from tests.pipeline import cfcheck
from tests.pipeline.test_sweep import TINY, sphsweep

# The one thing cfchecker may still say, and why it stays: a text label coordinate of a dimension
# (scenario, or model with two models) is a char array under the dimension's name,
# scenario(scenario, scenario_nchar), which CF 5 advises against; under another name
# `ds.sel(scenario="dam")` would not work on a plain xr.open_dataset.
LABEL_WARNING = re.compile(r"^(\w+): \(5\): Possible incorrect declaration of a coordinate variable\.$")


def _allowed(path, warning) -> bool:
    m = LABEL_WARNING.match(warning)
    if not m:
        return False
    with xr.open_dataset(path) as ds:
        name = m.group(1)
        return name in ds.dims and name in ds.coords and _text(ds[name])


@pytest.fixture(scope="module")
def real(tmp_path_factory):
    """A real two-case sweep (dam and single_stream at one viscosity, one model): its sweep.nc and
    both diagnostics.nc."""
    d = tmp_path_factory.mktemp("cf")
    r = sphsweep("+scenario=dam,single_stream", "viscosity=0.25", *TINY, "recording=false",
                 f"hydra.sweep.dir={d}", "-m")
    assert r.returncode == 0, r.stderr[-3000:]
    cases = sorted(d.rglob("diagnostics.nc"))
    assert len(cases) == 2
    return d / "sweep.nc", cases


def _case(root, name, model, mu, n_times, status="completed"):
    """A case's diagnostics.nc written by the real writer, without running the solver."""
    t = 0.1 * np.arange(n_times)
    records = [dict(kinetic_energy=1.0 + k, max_speed=0.5, n_active=100.0) for k in range(n_times)]
    snaps = [dict(t=t[k], x=np.linspace(0, 1, 5), y=np.zeros(5), speed=np.ones(5)) for k in (0, n_times - 1)]
    coords = dict(scenario="dam", viscosity=mu, model=model)
    attrs = dict(title=name, status=status, reason="" if status == "completed" else "blew up",
                 model=model, scenario="dam", viscosity=mu, sweep_coords=json.dumps(coords),
                 case_dir=str(root / name), steps=10, wall_s=1.0, t_end_reached=t[-1], info_n_fluid=5,
                 info_dx=0.1)
    (root / name).mkdir()
    dataset.write_atomic(dataset.case_dataset(t, records, snaps, attrs), root / name / "diagnostics.nc")


@pytest.fixture(scope="module")
def two_models(tmp_path_factory):
    """A gathered sweep over two models and two viscosities with one grid point never run."""
    d = tmp_path_factory.mktemp("cf2")
    _case(d, "a", "wcsph", 0.25, 4)
    _case(d, "b", "wcsph", 2.5, 6, status="diverged")
    _case(d, "c", "paper", 0.25, 3)
    dataset.gather(d, d / "sweep.nc")
    return d / "sweep.nc"


def _files(real, two_models):
    sweep, cases = real
    return [sweep, *cases, two_models]


def _text(v) -> bool:
    return v.dtype.kind in "OUS"


def test_time_axis_conventions_units_and_names(real, two_models):
    for path in _files(real, two_models):
        with xr.open_dataset(path) as ds:
            assert ds.attrs["Conventions"] == dataset.CONVENTIONS, path
            assert re.fullmatch(r"CF-1\.\d+", ds.attrs["Conventions"])
            # cf_xarray finds the time axis by its attributes (simulated seconds, no calendar).
            assert ds.cf.axes["T"] == ["time"], (path, ds.cf.axes)
            assert ds.cf["T"].name == "time" and ds.cf["time"].name == "time"
            assert ds["time"].attrs["units"] == "s"
            for name, v in ds.variables.items():
                assert v.attrs.get("long_name"), (path, name)
                if v.ndim and not _text(v):
                    assert v.attrs.get("units"), (path, name)


def test_units_are_udunits_strings(real, two_models):
    cf_units = pytest.importorskip("cf_units", reason="cf-units (test extra) checks the units strings")
    for path in _files(real, two_models):
        with xr.open_dataset(path) as ds:
            for name, v in ds.variables.items():
                if "units" in v.attrs:
                    cf_units.Unit(v.attrs["units"])  # ValueError on a string UDUNITS cannot read


def test_text_is_char_arrays(real, two_models):
    """CF 2.2 allows no netCDF string type: text variables are char arrays, read back as text."""
    import netCDF4

    for path in _files(real, two_models):
        with netCDF4.Dataset(path) as f:
            for name, v in f.variables.items():
                assert not isinstance(v.datatype, netCDF4.VLType), (path, name)
    with xr.open_dataset(two_models) as ds:
        assert ds["status"].sel(model="paper", viscosity=2.5).item() == ""  # never run
        assert ds["status"].sel(model="wcsph", viscosity=2.5).item() == "diverged"
        assert ds["reason"].sel(model="wcsph", viscosity=2.5).item() == "blew up"
        assert sorted(ds["model"].values.tolist()) == ["paper", "wcsph"]


def test_one_model_is_no_dimension_and_selection_is_one_case(real):
    sweep, _ = real
    with xr.open_dataset(sweep) as ds:
        assert "model" not in ds.dims and ds["model"].item() == "wcsph"
        case = ds.sel(scenario="dam", viscosity=0.25)
        assert case["kinetic_energy"].dims == ("time",)
        assert case["status"].item() == "completed"
        assert ds["viscosity"].attrs["units"] == "Pa s"
        assert "model=wcsph" in ds["viscosity"].attrs["comment"] and "paper" not in ds["viscosity"].attrs["comment"]


def test_two_models_stay_a_dimension_and_viscosity_says_both(two_models):
    with xr.open_dataset(two_models) as ds:
        assert ds["kinetic_energy"].dims == ("scenario", "viscosity", "model", "time")
        comment = ds["viscosity"].attrs["comment"]
        assert "model=paper" in comment and "model=wcsph" in comment
        # A case's own file says what its units mean for its model.
    with xr.open_dataset(two_models.parent / "c" / "diagnostics.nc") as c:
        assert "Table 1" in c.attrs["comment"]


def test_model_field_units_name_model_fields():
    numeric = {f.name for f in fields(Model) if f.type in ("float", "int", float, int)}
    assert set(dataset.MODEL_FIELD_UNITS) <= numeric


def _cfchecker_or_skip():
    lib, _, source = cfcheck.udunits2()
    if lib is None:
        pytest.skip(f"cfchecker cannot run: {source}")
    pytest.importorskip("cfchecker", reason="cfchecker (test extra) is not installed")


def test_cfchecker_finds_no_error(real, two_models):
    _cfchecker_or_skip()
    report = cfcheck.check(_files(real, two_models))
    for path, msgs in report.items():
        assert msgs["FATAL"] == [] and msgs["ERROR"] == [], (path, msgs)
        unexpected = [w for w in msgs["WARN"] if not _allowed(path, w)]
        assert unexpected == [], (path, unexpected)


def test_cfchecker_can_fail():
    """The check is not blind: the pre-fix sweep.nc shape (netCDF strings, no Conventions,
    unitless coordinates) gives errors."""
    _cfchecker_or_skip()
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as tmp:
        bad = Path(tmp) / "bad.nc"
        xr.Dataset({"status": ("case", np.array(["completed", "failed"], dtype=object))},
                   coords={"viscosity": ("case", [0.25, 2.5])}).to_netcdf(
            bad, engine="netcdf4", encoding={"status": {"dtype": str}})
        msgs = cfcheck.check([bad])[str(bad)]
    assert any("vlen" in m for m in msgs["ERROR"]), msgs
    assert any("Conventions" in m for m in msgs["WARN"]), msgs
