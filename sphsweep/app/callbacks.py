"""Hydra callbacks: at the end of a multirun, gather the sweep, draw the figures, print the summary.

Hydra calls on_multirun_end only when no job raised; cases catch their own failures (run.py), so
it runs whenever the sweep ran. `python -m sphsweep.gather DIR` does the same by hand.
"""

import logging
from pathlib import Path

from hydra.experimental.callback import Callback

log = logging.getLogger("sphsweep")


class GatherOnMultirunEnd(Callback):
    def on_multirun_end(self, config, **kwargs) -> None:
        from ..gather import gather_and_report

        sweep_dir = Path(config.hydra.sweep.dir)
        # expect_divergence (set by +experiment=stability): diverged cases are results, not errors.
        code = gather_and_report(sweep_dir, expect_divergence=bool(config.get("expect_divergence", False)))
        if code:
            # Hydra exits 0 when every job returned; a sweep with failed (or, unless divergence is
            # expected, diverged) cases must not.
            raise SystemExit(code)
