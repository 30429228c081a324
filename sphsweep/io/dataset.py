"""Per-case diagnostics datasets and the gathered sweep: the only import of xarray and netCDF4.

A case's `diagnostics.nc` holds its diagnostics on `time` (an exact grid k · every), snapshots of
particle positions and speeds on (snapshot, particle), and global attributes: the resolved config
(YAML), versions, the case's coordinates in the sweep, and its status. Files are written to a
temporary name and renamed, so a killed case never leaves a file that looks complete.
"""

import json
import os
from pathlib import Path

import numpy as np
import xarray as xr

from ..diagnostics import SUMMARIES, VARIABLES

STATUSES = ("completed", "diverged", "failed")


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
    coords = {"time": xr.Variable("time", np.asarray(times, dtype=float),
                                  {"long_name": "simulated time", "units": "s"})}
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
                                         {"long_name": "snapshot index"})
        coords["particle"] = xr.Variable("particle", np.arange(n), {"long_name": "fluid particle (by id)"})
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


def write_atomic(ds: xr.Dataset, path: Path) -> None:
    """Write ds to path through a temporary file in the same folder and a rename."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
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
    The dimensions are the keys of each case's coordinates (scenario, viscosity, model and
    whatever else was swept); per-case status, reason and run totals become variables over them.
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
    # scenario, viscosity and model first (they always stay dimensions), then the swept keys.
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
    combined = []
    for ds, coords in parts:
        ds = ds.drop_encoding()
        info = {
            "status": ds.attrs.get("status", "failed"),
            "reason": ds.attrs.get("reason", ""),
            "case_dir": str(Path(ds.attrs.get("case_dir", "")).name),
        }
        ds = ds.assign({k: xr.Variable((), v) for k, v in info.items()})
        ds = ds.assign(total_steps=xr.Variable((), float(ds.attrs.get("steps", np.nan))),
                       total_wall_time=xr.Variable((), float(ds.attrs.get("wall_s", np.nan)),
                                                   {"units": "s"}),
                       end_time_reached=xr.Variable((), float(ds.attrs.get("t_end_reached", np.nan)),
                                                    {"units": "s"}),
                       total_particle_steps=xr.Variable((), float(ds.attrs.get("particle_steps", np.nan))),
                       wall_catches=xr.Variable((), float(ds.attrs.get("wall_catches", np.nan)),
                                                {"long_name": "fluid particles the wall backstop put back"}),
                       stepping_wall_time=xr.Variable((), float(ds.attrs.get("stepping_wall_s", np.nan)),
                                                      {"long_name": "wall time spent stepping (compile apart)", "units": "s"}),
                       compile_time=xr.Variable((), float(ds.attrs.get("compile_s", np.nan)),
                                                {"long_name": "JIT compile or cache load before the first step", "units": "s"}),
                       n_fluid=xr.Variable((), float(ds.attrs.get("info_n_fluid", np.nan))),
                       spacing=xr.Variable((), float(ds.attrs.get("info_dx", np.nan)),
                                           {"long_name": "particle spacing", "units": "m"}),
                       tank_width=xr.Variable((), float(ds.attrs.get("info_tank_width", np.nan)),
                                              {"long_name": "inner width of the tank", "units": "m"}))
        # A validation scene's summary errors become variables over the sweep's dimensions.
        ds = ds.assign({k: xr.Variable((), float(ds.attrs[k]), {"long_name": doc})
                        for k, doc in SUMMARIES.items() if k in ds.attrs})
        if "error_name" in ds.attrs:
            ds = ds.assign(error_name=xr.Variable((), str(ds.attrs["error_name"])))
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
    # A key set on the command line but not swept (one value in every case) is kept as a scalar
    # coordinate, not a dimension of length 1; scenario, viscosity and model always stay dimensions.
    for k in keys[3:]:
        if sweep.sizes[k] == 1:
            sweep = sweep.squeeze(k)
    keys = [k for k in keys if k in sweep.dims]
    sweep.attrs = {"title": "sphsweep gathered sweep", "sweep_dir": str(sweep_dir),
                   "n_cases": len(parts), "dimensions": json.dumps(keys)}
    if out is not None:
        for name in sweep.variables:
            if sweep[name].dtype.kind in "OU":
                sweep[name] = sweep[name].astype(str)
                sweep[name].encoding = {"dtype": str}
        write_atomic(sweep, out)
    return sweep
