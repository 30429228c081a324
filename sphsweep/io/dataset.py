"""Per-case diagnostics datasets and the gathered sweep: the only import of xarray and netCDF4.

A case's `diagnostics.nc` holds its diagnostics on `time` (an exact grid k · every), snapshots of
particle positions and speeds on (snapshot, particle), and global attributes: the resolved config
(YAML), versions, the case's coordinates in the sweep, and its status. Files are written to a
temporary name and renamed, so a killed case never leaves a file that looks complete.

Both files follow CF-1.8 (the newest version cfchecker 4.1 checks; nothing of 1.9–1.10 is used):
every variable has a long_name and, where it has a dimension, units (UDUNITS strings; "1" for
ratios, counts and indices); cf_xarray finds `time` as the T axis (TIME_ATTRS says how); text is
written as char arrays (CF 2.2 has no variable-length strings). tests/pipeline/test_cf.py runs
cfchecker and cf_xarray on both.
"""

import json
import os
from pathlib import Path

import numpy as np
import xarray as xr

from ..diagnostics import SUMMARIES, VARIABLES

STATUSES = ("completed", "diverged", "failed")
CONVENTIONS = "CF-1.8"
# Simulated seconds from the start of the run. CF's time coordinate (axis T, standard_name time)
# needs a reference date ("s since ...") and a calendar: a simulation has neither, xarray would turn
# such a time into dates, and cfchecker rejects axis T without them. So `time` is a plain
# coordinate in s, and its long_name "time" is what cf_xarray finds the T axis by (ds.cf["T"]).
TIME_ATTRS = {"long_name": "time", "units": "s",
              "comment": "simulated time since the start of the run (no reference date, no calendar)"}

# What the units attributes mean, by model (core/models.py): the labels are SI for both, and
# `paper` computes with the report's Table 1 numbers as they are, in the same SI reading.
UNIT_SYSTEMS = {
    "wcsph": "SI: lengths in m, times in s, densities in kg m-3, masses and energies per unit "
             "depth (2D), dynamic viscosity in Pa s; the fluid is water",
    "paper": "the report's Table 1 gives numbers without units; the paper model computes with "
             "them unchanged, times in s and densities in kg m-3 (core/models.py), so its values "
             "are SI for that system: a tank 5 m wide, g = 0.00981 m s-2, rest density 1 kg m-3, "
             "mu in Pa s. It is not water: a paper and a wcsph case at equal mu are different flows",
}


def case_dataset(times: np.ndarray, records: list[dict], snapshots: list[dict], attrs: dict,
                 dims: dict | None = None, emitters: np.ndarray | None = None) -> xr.Dataset:
    """A case's dataset from its output records (one dict of diagnostics per time).

    dims: the coordinates of array-valued diagnostics, {dim: (values, long_name, units)}.
    emitters: the case's emitter table (n_nozzles, core.emitters.N_COLUMNS) after the run, or None;
    its nozzles' centre, width, opening time and the time of the last row they poured become
    `nozzle_x`, `nozzle_y`, `nozzle_width` (m), `nozzle_start` and `nozzle_stop` (s; NaN while a
    nozzle still had particles to pour at the end) on a `nozzle` dimension, so figures can draw
    the nozzles from the data.
    """
    data = {}
    coords = {"time": xr.Variable("time", np.asarray(times, dtype=float), dict(TIME_ATTRS))}
    for dim, (values, long_name, units) in (dims or {}).items():
        coords[dim] = xr.Variable(dim, np.asarray(values, dtype=float),
                                  {"long_name": long_name, "units": units})
    names = [k for k in VARIABLES if records and k in records[0]]
    for k in names:
        spec = VARIABLES[k]
        long_name, units = spec[0], spec[1]
        if len(spec) == 3:
            n = coords[spec[2]].size
            col = np.array([np.broadcast_to(np.asarray(r.get(k, np.nan), dtype=float), (n,))
                            for r in records])
            data[k] = xr.Variable(("time", spec[2]), col, {"long_name": long_name, "units": units})
            continue
        data[k] = xr.Variable("time", np.array([r.get(k, np.nan) for r in records], dtype=float),
                              {"long_name": long_name, "units": units})
    if snapshots:
        n = max(s["x"].shape[0] for s in snapshots)

        def pad(key):
            out = np.full((len(snapshots), n), np.nan)
            for i, s in enumerate(snapshots):
                out[i, : s[key].shape[0]] = s[key]
            return out

        data["particle_x"] = xr.Variable(("snapshot", "particle"), pad("x"),
                                         {"long_name": "fluid particle x position", "units": "m"})
        data["particle_y"] = xr.Variable(("snapshot", "particle"), pad("y"),
                                         {"long_name": "fluid particle y position", "units": "m"})
        data["particle_speed"] = xr.Variable(("snapshot", "particle"), pad("speed"),
                                             {"long_name": "fluid particle speed", "units": "m s-1"})
        coords["snapshot"] = xr.Variable("snapshot", np.arange(len(snapshots)),
                                         {"long_name": "snapshot index (its time: snapshot_time)",
                                          "units": "1"})
        coords["particle"] = xr.Variable("particle", np.arange(n),
                                         {"long_name": "fluid particle (by id)", "units": "1"})
        data["snapshot_time"] = xr.Variable("snapshot", np.array([s["t"] for s in snapshots]),
                                              {"long_name": "time of the snapshot", "units": "s"})
    if emitters is not None and len(emitters):
        from ..core.emitters import ENEXT, EREMAIN, ESPACING, ESPEED, ESTART, EWIDTH, EX, EY

        table = np.asarray(emitters, dtype=float)
        # emit() moves a nozzle's next-row time on by one row interval after each row it pours.
        stop = np.where(table[:, EREMAIN] <= 0, table[:, ENEXT] - table[:, ESPACING] / table[:, ESPEED],
                        np.nan)
        coords["nozzle"] = xr.Variable("nozzle", np.arange(len(table)),
                                       {"long_name": "nozzle index", "units": "1"})
        for name, values, long_name, units in (
                ("nozzle_x", table[:, EX], "nozzle centre x", "m"),
                ("nozzle_y", table[:, EY], "nozzle centre y", "m"),
                ("nozzle_width", table[:, EWIDTH], "nozzle width", "m"),
                ("nozzle_start", table[:, ESTART], "time the nozzle opens", "s"),
                ("nozzle_stop", stop, "time the nozzle poured its last row", "s")):
            data[name] = xr.Variable("nozzle", values.copy(), {"long_name": long_name, "units": units})
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update({k: _attr(v) for k, v in attrs.items()})
    ds.attrs["Conventions"] = CONVENTIONS
    if attrs.get("model") in UNIT_SYSTEMS:
        ds.attrs["comment"] = f"units (model {attrs['model']}): {UNIT_SYSTEMS[attrs['model']]}"
    return ds


def _attr(v):
    """netCDF attributes take numbers and strings only (no bool, None or dict)."""
    if isinstance(v, bool):
        return int(v)
    if v is None:
        return ""
    if isinstance(v, (dict, list, tuple)):
        return json.dumps(v)
    return v


def _is_text(v: xr.Variable) -> bool:
    if v.dtype.kind in "US":
        return True
    return v.dtype.kind == "O" and all(isinstance(x, str) for x in np.asarray(v.values).ravel())


def write_atomic(ds: xr.Dataset, path: Path) -> None:
    """Write ds to path through a temporary file in the same folder and a rename.

    Text variables are written as char arrays with a `<name>_nchar` dimension (CF 2.2 has no
    netCDF string type; cfchecker 4.1 rejects it and then crashes); xarray reads them back as text.
    """
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    ds = ds.copy()
    for name, v in ds.variables.items():
        if _is_text(v):
            v.encoding = {"dtype": "S1", "char_dim_name": f"{name}_nchar"}
    try:
        ds.to_netcdf(tmp, engine="netcdf4")
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def find_cases(sweep_dir: Path) -> list[Path]:
    """Every case's diagnostics.nc under a sweep folder (the gathered sweep.nc excluded)."""
    return sorted(p for p in Path(sweep_dir).rglob("diagnostics.nc"))


def _placeholder(status: str, reason: str, case_dir: str) -> xr.Dataset:
    """A case with no readable diagnostics (its write failed, its folder was refused): its status
    and reason, so the sweep still shows it."""
    return xr.Dataset(attrs=dict(status=status, reason=reason, case_dir=case_dir))


def gather(sweep_dir: Path, out: Path | None = None, entries: list[dict] | None = None) -> xr.Dataset:
    """Gather the cases of a sweep into one dataset over (scenario, viscosity, …, time).

    entries: the sweep's manifest (io/manifest.py): exactly those cases, each case folder once (two
    jobs with equal values share one); a case whose diagnostics.nc is missing or unreadable is
    kept as a failed case with the reason. None: every diagnostics.nc under sweep_dir (a folder
    from before manifests, or one filled by hand); there an unreadable file is an error.
    The dimensions are the keys of each case's coordinates: scenario and viscosity always, model
    and every other key only where the sweep has more than one value of it (one value is a scalar
    coordinate: `ds.sel(scenario="dam", viscosity=0.25)` is then one case, with nothing to squeeze);
    per-case status, reason and run totals become variables over them.
    Without dask: each file is loaded, given its coordinates and merged with an outer join.
    Two different case folders at the same coordinates are an error (ValueError naming both).
    """
    sweep_dir = Path(sweep_dir)
    parts, keys, dirs = [], [], []
    if entries is None:
        paths = find_cases(sweep_dir)
        if not paths:
            raise FileNotFoundError(f"sweep_dir: no diagnostics.nc under {sweep_dir}")
        for p in paths:
            try:
                with xr.open_dataset(p, engine="netcdf4") as f:
                    ds = f.load()
                coords = json.loads(ds.attrs["sweep_coords"])
            except Exception as e:  # noqa: BLE001
                raise ValueError(f"{p} is unreadable ({type(e).__name__}: {e})") from None
            parts.append((ds, coords))
            dirs.append(str(p.parent))
    else:
        if not entries:
            raise FileNotFoundError(f"sweep_dir: no case of this sweep registered under {sweep_dir}")
        seen = {}
        for e in entries:
            # One case per folder: equal values (viscosity=1 and 1.0) are one case; a folder that
            # was refused to a colliding case is reported under that case's own coordinates.
            ident = (e.get("case_dir"), e.get("result_key"))
            if ident in seen:
                continue
            seen[ident] = True
            case_dir = sweep_dir / e["case_dir"]
            ds = None
            if e.get("written"):
                try:
                    with xr.open_dataset(case_dir / "diagnostics.nc", engine="netcdf4") as f:
                        ds = f.load()
                    if ds.attrs.get("result_key") != e.get("result_key"):
                        ds = _placeholder("failed", f"{case_dir}/diagnostics.nc holds another "
                                          "case's result (written after this case ended)", case_dir.name)
                except Exception as err:  # noqa: BLE001
                    ds = _placeholder("failed", f"{case_dir}/diagnostics.nc is unreadable "
                                      f"({type(err).__name__}: {err})", case_dir.name)
            if ds is None:
                # No diagnostics: whatever the entry last said (running, or a write that failed).
                ds = _placeholder("failed", e.get("reason") or "the case ended without writing diagnostics.nc",
                                  case_dir.name)
            parts.append((ds, e.get("coords", {})))
            dirs.append(str(case_dir))
    # scenario, viscosity and model first, then the swept keys.
    keys = ["scenario", "viscosity", "model"]
    for _, coords in parts:
        for k in coords:
            if k not in keys:
                keys.append(k)
    where = {}
    for (_, coords), d in zip(parts, dirs):
        point = tuple(str(coords.get(k, "")) for k in keys)
        if point in where and where[point] != d:
            raise ValueError(f"two cases at the same coordinates "
                             f"({', '.join(f'{k}={v}' for k, v in zip(keys, point))}): "
                             f"{where[point]} and {d}")
        where[point] = d
    combined, models = [], set()
    for ds, coords in parts:
        ds = ds.drop_encoding()
        info = {
            "status": ds.attrs.get("status", "failed"),
            "reason": ds.attrs.get("reason", ""),
            "case_dir": str(Path(ds.attrs.get("case_dir", "")).name),
        }
        ds = ds.assign({k: xr.Variable((), v, CASE_VARIABLES[k][1]) for k, v in info.items()})
        ds = ds.assign({k: xr.Variable((), float(ds.attrs.get(attr, np.nan)), a)
                        for k, (attr, a) in CASE_VARIABLES.items() if k not in info})
        # A validation scene's summary errors (ratios, all of them) become variables over the sweep's dimensions.
        ds = ds.assign({k: xr.Variable((), float(ds.attrs[k]), {"long_name": doc, "units": "1"})
                        for k, doc in SUMMARIES.items() if k in ds.attrs})
        if "error_name" in ds.attrs:
            ds = ds.assign(error_name=xr.Variable((), str(ds.attrs["error_name"]),
                                                  {"long_name": "the name of the scene's headline error"}))
        models.add(str(coords.get("model", "")))
        ds.attrs = {}
        combined.append(ds)
    # Each case is one point of the (scenario, viscosity, …) grid. The cases are stacked along a
    # `case` dimension (aligning only time, particle and the probes, outer join) and the stack is
    # then unstacked onto the grid once: memory grows with the grid, not with its square, as an
    # xr.merge of cases each expanded onto the grid did (216 cases: 5.2 GB).
    stack = xr.concat(combined, dim="case", join="outer", data_vars="all", coords="minimal",
                      compat="override", combine_attrs="override")
    stack = stack.assign_coords({k: ("case", [coords.get(k, "") for _, coords in parts]) for k in keys})
    sweep = stack.set_index(case=keys).unstack("case")
    sweep = sweep.transpose(*keys, ...)
    # The stacking keeps values, not every variable's units and long_name: take them from the cases.
    for name in list(sweep.variables):
        for ds in combined:
            if name in ds.variables:
                sweep.variables[name].attrs.update(ds.variables[name].attrs)
                break
    for k in ("status", "reason", "case_dir", "error_name"):
        if k in sweep:
            sweep[k] = sweep[k].fillna("").astype(str)
    # A key with one value in every case (model in a one-model sweep, a key set on the command line
    # but not swept) is kept as a scalar coordinate, not a dimension of length 1 every selection
    # would have to squeeze; scenario and viscosity, the axes of the Fig. 1 grid, always stay
    # dimensions. analysis/stability_maps.py puts model back as a dimension for its maps.
    for k in keys[2:]:
        if sweep.sizes[k] == 1:
            sweep = sweep.squeeze(k)
    for k in keys:
        sweep[k].attrs.update(_key_attrs(k, sweep[k], models))
    keys = [k for k in keys if k in sweep.dims]
    sweep.attrs = {"title": "sphsweep gathered sweep", "Conventions": CONVENTIONS,
                   "sweep_dir": str(sweep_dir), "n_cases": len(parts), "dimensions": json.dumps(keys)}
    if out is not None:
        for name in sweep.variables:
            if sweep[name].dtype.kind in "OU":
                sweep[name] = sweep[name].astype(str)
        write_atomic(sweep, out)
    return sweep


# Per-case variables of the sweep: name -> (the case's attribute, attributes); status, reason and
# case_dir are text, the others numbers.
CASE_VARIABLES = {
    "status": ("status", {"long_name": "how the case ended: completed, diverged or failed "
                                       "(empty: no case at this point of the grid)"}),
    "reason": ("reason", {"long_name": "why the case diverged or failed"}),
    "case_dir": ("case_dir", {"long_name": "the case's folder in the sweep folder"}),
    "total_steps": ("steps", {"long_name": "time steps taken", "units": "1"}),
    "total_wall_time": ("wall_s", {"long_name": "wall-clock time of the case", "units": "s"}),
    "end_time_reached": ("t_end_reached", {"long_name": "simulated time reached", "units": "s"}),
    "total_particle_steps": ("particle_steps", {"long_name": "fluid particle updates: active "
                                                "fluid particles summed over the steps", "units": "1"}),
    "wall_catches": ("wall_catches", {"long_name": "fluid particles the wall backstop put back",
                                      "units": "1"}),
    "stepping_wall_time": ("stepping_wall_s", {"long_name": "wall time spent stepping (compile apart)",
                                               "units": "s"}),
    "compile_time": ("compile_s", {"long_name": "JIT compile or cache load before the first step",
                                   "units": "s"}),
    "n_fluid": ("info_n_fluid", {"long_name": "fluid particles of the case (a stream's: all it "
                                              "will emit)", "units": "1"}),
    "spacing": ("info_dx", {"long_name": "particle spacing", "units": "m"}),
    "tank_width": ("info_tank_width", {"long_name": "inner width of the tank", "units": "m"}),
}

# Units of the numeric model fields (core/models.py) in the SI reading of UNIT_SYSTEMS, for a swept
# model.<field>; every field not listed is a ratio, a factor, a count or a switch ("1").
# tests/pipeline/test_cf.py holds this table to the Model dataclass.
MODEL_FIELD_UNITS = {"length_scale": "m", "rho0": "kg m-3", "gravity": "m s-2", "gas_k": "m2 s-2",
                     "v_max": "m s-1", "dt": "s"}


def _key_attrs(key: str, values: xr.DataArray, models: set) -> dict:
    """long_name and units of the sweep coordinate `key` (a key of the cases' sweep_coords)."""
    if key == "scenario":
        return {"long_name": "scene (sphsweep/scenes)"}
    if key == "model":
        return {"long_name": "model preset (sphsweep/core/models.py)"}
    if key == "viscosity":
        note = "; ".join(f"model={m}: {UNIT_SYSTEMS[m]}" for m in sorted(models) if m in UNIT_SYSTEMS)
        return {"long_name": "dynamic viscosity mu", "units": "Pa s", "comment": note}
    # Any other key is the config key with its dots as underscores (main.sweep_coords).
    group, _, field = key.partition("_")
    dotted = f"{group}.{field}" if group in ("scenario", "model") else key
    out = {"long_name": f"config key {dotted}"}
    if values.dtype.kind not in "iuf":
        return out  # a name or a list as text: a label, no units
    if group == "scenario":
        # The scenes' parameters are in units of L and of their time unit (scenes/), that is ratios,
        # except the spacing, in the model's length unit.
        out["units"] = "m" if field == "spacing" else "1"
        if field != "spacing":
            out["comment"] = "a scene parameter: a count, or in the scene's units (lengths over L, times over its time unit)"
    elif group == "model":
        out["units"] = MODEL_FIELD_UNITS.get(field, "1")
    elif key in ("snapshots", "record_every", "threads", "recording", "overwrite", "progress",
                 "expect_divergence"):
        out["units"] = "1"
    return out
