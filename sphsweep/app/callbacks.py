"""Hydra callbacks: a single run's input refused before its folder is made; a sweep's id at its
start; at its end, gather exactly its cases, draw the figures, print the summary.

RefuseBadInput.on_run_start runs before Hydra makes a single run's output folder (and writes
.hydra/ and the log into it): a refused input leaves no folder behind.

on_multirun_start runs in the launching process before any job: it makes the sweep's id (which
the jobs, in this process or in a launcher's workers, find in their environment and write their
manifest entries under: io/manifest.py) and removes the sweep.nc and figures of an earlier sweep
into the same folder, so that a gather that fails leaves nothing that looks current.
Hydra calls on_multirun_end only when no job raised; cases catch their own failures (run.py), so
it runs whenever the sweep ran. `python -m sphsweep.analysis.gather DIR` does the same by
hand.
"""

import copy
import logging
import os
from pathlib import Path

from hydra.experimental.callback import Callback
from omegaconf import open_dict, read_write

from ..io import manifest

log = logging.getLogger("sphsweep")


class RefuseBadInput(Callback):
    def on_run_start(self, config, **kwargs) -> None:
        from .main import validate_or_exit

        # The case's own keys, as the job will see them (Hydra's run_job drops `hydra` likewise).
        task = copy.deepcopy(config)
        with read_write(task), open_dict(task):
            del task["hydra"]
        validate_or_exit(task)


class GatherOnMultirunEnd(Callback):
    def on_multirun_start(self, config, **kwargs) -> None:
        from ..analysis.gather import remove_gathered

        sweep_dir = Path(config.hydra.sweep.dir)
        os.environ[manifest.ENV] = manifest.new_sweep_id()
        remove_gathered(sweep_dir)

    def on_multirun_end(self, config, **kwargs) -> None:
        from ..analysis.gather import gather_and_report
        from .main import PHASE

        sweep_dir = Path(config.hydra.sweep.dir)
        PHASE["now"] = "gather"
        # expect_divergence (set by +experiment=stability): diverged cases are results, not errors.
        code = gather_and_report(sweep_dir, expect_divergence=bool(config.get("expect_divergence", False)),
                                 sweep_id=os.environ.get(manifest.ENV))
        if code:
            # Hydra exits 0 when every job returned, and turns an exception raised here into a
            # warning; a sweep with failed (or, unless divergence is expected, diverged) cases, or
            # a gather that failed, must not exit 0: SystemExit passes through.
            raise SystemExit(code)
