"""One case, start to finish: config → scene → solver → observers → files. Never raises for a
failing case: the failure is recorded in the case's files and returned."""

import json
import logging
import math
import platform
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np

from .. import __version__
from ..core.jit import source_hash
from ..core.solver import Solver
from ..diagnostics import sample
from ..io.dataset import case_dataset, write_atomic
from ..scenes import get_scene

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


def versions() -> dict:
    import hydra
    import netCDF4
    import rerun
    import xarray

    return dict(sphsweep=__version__, python=platform.python_version(), numpy=np.__version__,
                numba=numba.__version__, xarray=xarray.__version__, netCDF4=netCDF4.__version__,
                rerun_sdk=rerun.__version__, hydra_core=hydra.__version__)


def git_revision() -> str:
    import subprocess

    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5,
                             cwd=Path(__file__).parent)
        return out.stdout.strip() if out.returncode == 0 else ""
    except (OSError, subprocess.SubprocessError):
        return ""


FINAL = ("completed", "diverged")


class CaseInterrupted(BaseException):
    """SIGINT or SIGTERM arrived: the case stops at its next output and writes nothing final.

    A BaseException, so neither a case's own failure handling nor Hydra's turns it into a result.
    """

    def __init__(self, signum: int):
        super().__init__(f"interrupted by signal {signum}")
        self.signum = signum


_SIGNAL = {"received": None}


def install_signal_handlers() -> None:
    """Turn SIGINT and SIGTERM into a flag that the running case checks at each output.

    Python's own KeyboardInterrupt can fire inside foreign callbacks (logging, Rerun's or netCDF's
    code), where it is printed and ignored and the sweep goes on as if nothing happened; a flag
    checked in our observer always stops the case (tests/pipeline/test_reliability.py). A second
    signal while stopping restores the default behaviour.
    """
    import signal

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


def previous_result(out_dir: Path, config_yaml: str, case_name: str) -> CaseResult | None:
    """The recorded outcome of this case if it already ran to a final status with the same config.

    A diverged case is final too (the same config diverges the same way); a failed one is rerun.
    """
    path = out_dir / "diagnostics.nc"
    if not path.exists():
        return None
    import xarray as xr

    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            attrs = dict(ds.attrs)
            ke = float(ds["kinetic_energy"].values[-1]) if "kinetic_energy" in ds and ds.sizes.get("time") else math.nan
    except (OSError, ValueError, KeyError):
        return None
    if attrs.get("status") not in FINAL or strip_switches(attrs.get("config", "")) != strip_switches(config_yaml):
        return None
    # The same config run by other physics (an edited core, a changed model default) is not the
    # same case: the core's source hash (the one that keys numba's cache) must match too.
    if attrs.get("core_source") != source_hash():
        return None
    return CaseResult(case_name, str(attrs["status"]), str(attrs.get("reason", "")),
                      float(attrs.get("t_end_reached", math.nan)), int(attrs.get("steps", 0)),
                      float(attrs.get("wall_s", math.nan)), ke)


def strip_switches(config_yaml: str) -> str:
    """The config without the keys that do not change results (overwrite, progress,
    expect_divergence)."""
    return "\n".join(line for line in config_yaml.splitlines()
                     if not line.startswith(("overwrite:", "progress:", "expect_divergence:")))


def clean_stale(out_dir: Path) -> None:
    """Remove temporary files an interrupted earlier attempt left (they never look complete)."""
    for p in out_dir.glob(".*.tmp-*"):
        p.unlink(missing_ok=True)


class Progress:
    """A per-case progress bar of simulated time (tqdm on a terminal, else a log line every 10 %)."""

    def __init__(self, name: str, end_time: float):
        import sys

        self.name, self.end, self.next_pct = name, end_time, 10
        self.bar = None
        if sys.stderr.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=end_time, desc=name, unit="s sim", leave=False,
                            bar_format="{desc}: {percentage:3.0f}%|{bar}| t={n:.4g}/{total:.4g} s [{elapsed}<{remaining}]")

    def __call__(self, sv) -> None:
        if self.bar is not None:
            self.bar.update(sv.t - self.bar.n)
        elif self.end > 0 and 100 * sv.t / self.end >= self.next_pct:
            log.info("%s: %3d %% (t = %.4g of %.4g s, %d steps)", self.name,
                     int(100 * sv.t / self.end), sv.t, self.end, sv.step_count)
            while self.next_pct <= 100 * sv.t / self.end:
                self.next_pct += 10

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def run_case(run, out_dir: Path, case_name: str, sweep_coords: dict, config_yaml: str) -> CaseResult:
    """Run one validated case into out_dir, writing diagnostics.nc and particles.rrd.

    A case already completed (or diverged) with the same resolved config is skipped and its
    recorded outcome returned, unless run.overwrite.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if not run.overwrite:
        done = previous_result(out_dir, config_yaml, case_name)
        if done is not None:
            log.info("%s: already %s with this config, skipped (overwrite=true reruns it)",
                     case_name, done.status)
            return done
    clean_stale(out_dir)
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

            recording = Recording(out_dir / "particles.rrd", case, case_name,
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
    if recording is not None:
        recording.close(keep=True)
    attrs = dict(
        title=f"sphsweep diagnostics: {case_name}", Conventions="CF-1.10",
        status=status, reason=reason, t_fail=t_fail,
        t_end_reached=solver.t if solver is not None else 0.0,
        steps=solver.step_count if solver is not None else 0,
        wall_s=wall, stepping_wall_s=solver.wall_s if solver is not None else 0.0,
        compile_s=solver.compile_s if solver is not None else 0.0,
        particle_steps=solver.particle_steps if solver is not None else 0,
        wall_catches=solver.wall_catches if solver is not None else 0,
        scenario=run.scene, model=run.model.name, viscosity=run.viscosity,
        sweep_coords=json.dumps(sweep_coords), case_dir=str(out_dir), config=config_yaml,
        versions=json.dumps(versions()), git_revision=git_revision(), core_source=source_hash(),
        threads=run.threads,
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
    dims = case.coords if solver is not None else {}
    if records:
        ds = case_dataset(np.asarray(times), records, snapshots, attrs, dims)
    else:
        ds = case_dataset(np.zeros(0), [], [], attrs)
    write_atomic(ds, out_dir / "diagnostics.nc")
    ke = records[-1]["kinetic_energy"] if records else math.nan
    return CaseResult(case_name, status, reason, solver.t if solver is not None else 0.0,
                      solver.step_count if solver is not None else 0, wall, ke)
