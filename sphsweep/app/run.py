"""One case, start to finish: config → scene → solver → observers → files. Never raises for a
failing case: the failure is recorded in the case's files and returned."""

import hashlib
import json
import logging
import math
import os
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np
from filelock import FileLock, Timeout

from ..core.jit import source_hash
from ..core.solver import Solver
from ..diagnostics import sample
from ..io.dataset import case_dataset, write_atomic
from ..scenes import get_scene
from .provenance import git_revision, result_key, sources_hash, versions

log = logging.getLogger("sphsweep")


@dataclass
class CaseResult:
    """The outcome of a case, as printed in the sweep summary."""

    case: str
    status: str
    reason: str
    t_end: float
    steps: int
    wall_s: float
    kinetic_energy: float


FINAL = ("completed", "diverged")


class CaseInterrupted(BaseException):
    """SIGINT or SIGTERM arrived: the case stops at its next output and writes nothing final.

    A BaseException, so neither a case's own failure handling nor Hydra's turns it into a result.
    """

    def __init__(self, signum: int):
        super().__init__(f"interrupted by signal {signum}")
        self.signum = signum

    def __reduce__(self):
        # A launcher's worker (joblib, submitit) hands it back to the launching process pickled.
        return CaseInterrupted, (self.signum,)


_SIGNAL = {"received": None, "installed": None}


def install_signal_handlers() -> None:
    """Turn SIGINT and SIGTERM into a flag that the running case checks at each output.

    Python's own KeyboardInterrupt can fire inside foreign callbacks (logging, Rerun's or netCDF's
    code), where it is printed and ignored and the sweep goes on as if nothing happened; a flag
    checked in our observer always stops the case (tests/pipeline/test_reliability.py). A second
    signal while stopping restores the default behaviour.
    """
    import signal

    if _SIGNAL.get("installed") == os.getpid():
        return
    _SIGNAL["installed"] = os.getpid()

    def handler(signum, frame):
        if _SIGNAL["received"] is not None:
            signal.signal(signum, signal.SIG_DFL)
            signal.raise_signal(signum)
        _SIGNAL["received"] = signum

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, handler)


def check_interrupted() -> None:
    """Raise CaseInterrupted if a stop signal has arrived."""
    if _SIGNAL["received"] is not None:
        raise CaseInterrupted(_SIGNAL["received"])


def received_signal() -> int | None:
    """The stop signal this process received, if any."""
    return _SIGNAL["received"]


def file_sha256(path: Path) -> str:
    """sha256 of a file's bytes (a recording of 200 MB: about 0.3 s)."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def previous_result(out_dir: Path, key: str, case_name: str, recording: bool) -> CaseResult | None:
    """The recorded outcome of this case if it already ran to a final status with the same key
    (provenance.result_key: resolved config, sources, versions) and every file it wrote is there
    and whole; None otherwise (the case is run again).

    A diverged case is final too (the same config diverges the same way); a failed one is rerun.
    Anything unreadable or inconsistent, a damaged attribute included, means "run it again".
    """
    path = out_dir / "diagnostics.nc"
    if not path.exists():
        return None
    import xarray as xr

    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            attrs = dict(ds.attrs)
            ke = (float(ds["kinetic_energy"].values[-1])
                  if "kinetic_energy" in ds and ds.sizes.get("time") else math.nan)
        if attrs.get("status") not in FINAL or attrs.get("result_key") != key:
            return None
        rrd = out_dir / "particles.rrd"
        if recording:
            # The recording is part of the result: present, and the very bytes the case wrote.
            if not rrd.is_file() or rrd.stat().st_size != int(attrs["recording_bytes"]):
                return None
            if file_sha256(rrd) != attrs["recording_sha256"]:
                return None
        return CaseResult(case_name, str(attrs["status"]), str(attrs.get("reason", "")),
                          float(attrs["t_end_reached"]), int(attrs["steps"]),
                          float(attrs["wall_s"]), ke)
    except Exception as e:  # noqa: BLE001 - a damaged file of any kind is a case to rerun
        log.warning("%s: the previous result in %s is unreadable (%s: %s); running the case again",
                    case_name, out_dir, type(e).__name__, e)
        return None


def clean_stale(out_dir: Path) -> None:
    """Remove temporary files an interrupted earlier attempt left (they never look complete).

    Called only with the case's lock held (`run_case`), so no live writer's temporary is touched.
    """
    for p in out_dir.glob(".*.tmp-*"):
        p.unlink(missing_ok=True)


LOCK_NAME = ".case.lock"


def case_lock(out_dir: Path, case_name: str) -> FileLock:
    """The case folder's lock, acquired: one process at a time runs, skips or replaces a case
    (two sweeps on one folder, a launcher's workers given the same folder). Waits for the holder."""
    lock = FileLock(str(out_dir / LOCK_NAME))
    try:
        lock.acquire(timeout=0)
    except Timeout:
        log.info("%s: another process holds %s; waiting for it", case_name, out_dir / LOCK_NAME)
        lock.acquire()
    return lock


class CaseCollision(Exception):
    """Another case of the same sweep has this case's folder (hydra.sweep.subdir lacks a key)."""


# Off a terminal (a log file, a launcher's output), a progress line at most this often (s of
# wall time): a case of a few seconds says only where it writes and how it ended (main.py), and a
# long one says every so often how far it is and about how long it has left.
PROGRESS_EVERY_S = 10.0


class Progress:
    """A per-case progress bar of simulated time (tqdm on a terminal); off a terminal, a log line
    at most every `every_s` seconds of wall time (none for a case that ends sooner).

    end_time: the case's end (s of simulated time)."""

    def __init__(self, name: str, end_time: float, every_s: float = PROGRESS_EVERY_S,
                 tty: bool | None = None):
        import sys

        self.name, self.end, self.every_s = name, end_time, every_s
        self.t0 = self.last = time.perf_counter()
        self.bar = None
        if sys.stderr.isatty() if tty is None else tty:
            from tqdm import tqdm

            self.bar = tqdm(total=end_time, desc=name, unit="s sim", leave=False,
                            bar_format="{desc}: {percentage:3.0f}%|{bar}| t={n:.4g}/{total:.4g} s [{elapsed}<{remaining}]")

    def __call__(self, sv) -> None:
        if self.bar is not None:
            self.bar.update(sv.t - self.bar.n)
            return
        now = time.perf_counter()
        if now - self.last < self.every_s or not self.end > 0 or sv.finished:
            return
        self.last = now
        frac = min(sv.t / self.end, 1.0)
        left = (now - self.t0) * (1 - frac) / frac if frac > 0 else math.nan
        log.info("%s: %3d %% (t = %.4g of %.4g s, %d steps; about %.0f s left)", self.name,
                 int(100 * frac), sv.t, self.end, sv.step_count, left)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def run_case(run, out_dir: Path, case_name: str, sweep_coords: dict, config_yaml: str,
             membership=None) -> CaseResult:
    """Run one validated case into out_dir, writing particles.rrd (if recording) and diagnostics.nc.

    A case already completed (or diverged) with the same result key and whole files is skipped
    and its recorded outcome returned, unless run.overwrite. membership (io.manifest.Membership):
    the job's entry in its sweep's manifest, claimed before the case runs (a folder that another
    case of the same sweep holds is refused: the case fails, nothing is overwritten) and updated
    with the outcome. Never raises for a failing case.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    resolved = run.resolved()
    key = result_key(resolved)
    entry = dict(case=case_name, coords=sweep_coords, result_key=key)
    lock = case_lock(out_dir, case_name)
    try:
        if membership is not None:
            rel = membership.relative(out_dir)
            entry["case_dir"] = rel
            clash = [e for e in membership.others()
                     if e.get("case_dir") == rel and e.get("result_key") != key]
            if clash:
                reason = (f"CaseCollision: its folder {out_dir} is that of case {clash[0].get('case')!r} of "
                          "the same sweep (hydra.sweep.subdir must name every swept key); not run")
                log.error("%s failed: %s", case_name, reason)
                membership.write(**entry, status="failed", reason=reason, written=False)
                return CaseResult(case_name, "failed", reason, 0.0, 0, 0.0, math.nan)
            membership.write(**entry, status="running", reason="", written=False)
        res = None if run.overwrite else previous_result(out_dir, key, case_name, run.recording)
        if res is not None:
            log.info("%s: already %s with this config, sources and versions, skipped "
                     "(overwrite=true reruns it)", case_name, res.status)
        else:
            clean_stale(out_dir)
            res = _run(run, out_dir, case_name, sweep_coords, config_yaml, resolved, key)
        if membership is not None:
            written = (out_dir / "diagnostics.nc").exists() and not res.reason.startswith("WriteError")
            membership.write(**entry, status=res.status, reason=res.reason, written=written)
        return res
    finally:
        lock.release()


def _run(run, out_dir: Path, case_name: str, sweep_coords: dict, config_yaml: str, resolved: dict,
         key: str) -> CaseResult:
    """Run the case (run_case holds its lock); every file it writes is whole or absent."""
    # What the folder held belongs to another config (or to a damaged attempt): this case replaces
    # it, and a recording it will not write must not stay beside its diagnostics.
    if not run.recording:
        (out_dir / "particles.rrd").unlink(missing_ok=True)
    numba.set_num_threads(min(run.threads, numba.config.NUMBA_NUM_THREADS))
    records, times, snapshots = [], [], []
    status, reason, t_fail = "failed", "", math.nan
    recording = None
    solver = None
    t_start = time.perf_counter()
    try:
        case = get_scene(run.scene).build(run.model, run.viscosity, **run.scene_params)
        if run.inject_fault == "diverge":
            case.particles.v[case.particles.kind == 0] = np.nan
        solver = Solver(case.particles, case.domain, case.params, case.emitters)
        if run.recording:
            from ..io.recording import Recording

            recording = Recording(out_dir / "particles.rrd", case, sweep_coords,
                                  stride=run.record_every,
                                  speed_scale=case.info["expected_speed"])
        every = case.output_every
        snap_times = [case.end_time * (j + 1) / run.snapshots for j in range(run.snapshots)]

        def observe(sv):
            check_interrupted()
            k = len(times)
            d = sample(sv, case)
            # The solver lands exactly on k · every (and on the stop time of a diverged run).
            times.append(sv.t)
            records.append(d)
            if recording is not None:
                recording.log(k, sv.t, sv.state, d)
            if snap_times and sv.t >= snap_times[0] - 1e-9 * every or sv.finished:
                while snap_times and sv.t >= snap_times[0] - 1e-9 * every:
                    snap_times.pop(0)
                f = sv.state.fluid
                order = np.argsort(sv.state.pid[f])
                snapshots.append(dict(t=sv.t, x=sv.state.x[f, 0][order], y=sv.state.x[f, 1][order],
                                      speed=np.hypot(*sv.state.v[f].T)[order]))
            if run.inject_fault == "raise" and k == 3:
                raise RuntimeError("inject_fault=raise: a deliberate failure at output 3")

        observers = [observe]
        if run.progress:
            progress = Progress(case_name, case.end_time)
            observers.append(progress)
        try:
            res = solver.run(case.end_time, observers, every=every)
        finally:
            if run.progress:
                progress.close()
        status, reason = res.status, res.reason
        if status == "diverged":
            t_fail = solver.t_stop
            log.warning("%s diverged at t=%.4g s: %s", case_name, t_fail, reason)
    except Exception as e:  # a failing case is recorded, never allowed to take the sweep down
        status, reason = "failed", f"{type(e).__name__}: {e}"
        t_fail = solver.t if solver is not None else 0.0
        log.error("%s failed: %s\n%s", case_name, reason, traceback.format_exc())
    wall = time.perf_counter() - t_start
    rec_attrs = {}
    if recording is not None:
        try:
            recording.close(keep=True)
            rrd = out_dir / "particles.rrd"
            rec_attrs = dict(recording_frames=recording.frames, recording_bytes=rrd.stat().st_size,
                             recording_sha256=file_sha256(rrd))
        except Exception as e:  # noqa: BLE001 - a recording that cannot be written fails the case
            (out_dir / "particles.rrd").unlink(missing_ok=True)
            status, reason = "failed", f"WriteError: particles.rrd: {type(e).__name__}: {e}"
            log.error("%s failed: %s", case_name, reason)
    attrs = dict(
        title=f"sphsweep diagnostics: {case_name}",  # Conventions: io/dataset.py
        status=status, reason=reason, t_fail=t_fail,
        t_end_reached=solver.t if solver is not None else 0.0,
        steps=solver.step_count if solver is not None else 0,
        wall_s=wall, stepping_wall_s=solver.wall_s if solver is not None else 0.0,
        compile_s=solver.compile_s if solver is not None else 0.0,
        particle_steps=solver.particle_steps if solver is not None else 0,
        wall_catches=solver.wall_catches if solver is not None else 0,
        scenario=run.scene, model=run.model.name, viscosity=run.viscosity,
        sweep_coords=json.dumps(sweep_coords), case_dir=str(out_dir), config=config_yaml,
        resolved=json.dumps(resolved, sort_keys=True), result_key=key,
        sources_hash=sources_hash(), core_source=source_hash(),
        versions=json.dumps(versions()), git_revision=git_revision(), threads=run.threads,
        **rec_attrs,
    )
    if solver is not None and case.summarize is not None and records:
        try:
            summary = case.summarize(np.asarray(times), records, case)
        except Exception as e:  # a summary must never cost the case its diagnostics
            log.error("%s: summary failed: %s", case_name, e)
            summary = {}
        attrs.update(summary)
        if "error" in summary:
            log.info("%s: %s = %.4g", case_name, summary.get("error_name", "error"), summary["error"])
    if solver is not None:
        attrs.update({f"info_{k}": v for k, v in case.info.items() if isinstance(v, (int, float, str))})
        # The constants the compiled step ran with (core/params.py), derived ones included (c0, h,
        # the artificial viscosity's α as applied).
        attrs.update({f"params_{k}": (int(v) if isinstance(v, bool) else v)
                      for k, v in case.params._asdict().items() if isinstance(v, (int, float))})
    dims = case.coords if solver is not None else {}
    try:
        if records:
            ds = case_dataset(np.asarray(times), records, snapshots, attrs, dims,
                              emitters=case.emitters)
        else:
            ds = case_dataset(np.zeros(0), [], [], attrs)
        write_atomic(ds, out_dir / "diagnostics.nc")
    except Exception as e:  # noqa: BLE001 - a full disk, a vanished folder: the case failed
        # No diagnostics.nc of an earlier config may stay to be taken for this case's result.
        (out_dir / "diagnostics.nc").unlink(missing_ok=True)
        status, reason = "failed", f"WriteError: diagnostics.nc: {type(e).__name__}: {e}"
        log.error("%s failed: %s", case_name, reason)
    ke = records[-1]["kinetic_energy"] if records else math.nan
    return CaseResult(case_name, status, reason, solver.t if solver is not None else 0.0,
                      solver.step_count if solver is not None else 0, wall, ke)
