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


def run_case(run, out_dir: Path, case_name: str, sweep_coords: dict, config_yaml: str) -> CaseResult:
    """Run one validated case into out_dir, writing diagnostics.nc and particles.rrd."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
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
            k = len(times)
            d = sample(sv, case)
            times.append(k * every if sv.t < case.end_time - 1e-12 * case.end_time or
                         abs(sv.t - k * every) < 1e-9 * every else sv.t)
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

        res = solver.run(case.end_time, [observe], every=every)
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
        particle_steps=solver.particle_steps if solver is not None else 0,
        scenario=run.scene, model=run.model.name, viscosity=run.viscosity,
        sweep_coords=json.dumps(sweep_coords), case_dir=str(out_dir), config=config_yaml,
        versions=json.dumps(versions()), git_revision=git_revision(),
        threads=run.threads,
    )
    if records:
        ds = case_dataset(np.asarray(times), records, snapshots, attrs)
    else:
        ds = case_dataset(np.zeros(0), [], [], attrs)
    write_atomic(ds, out_dir / "diagnostics.nc")
    ke = records[-1]["kinetic_energy"] if records else math.nan
    return CaseResult(case_name, status, reason, solver.t if solver is not None else 0.0,
                      solver.step_count if solver is not None else 0, wall, ke)
