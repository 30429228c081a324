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
        code = gather_and_report(sweep_dir)
        if code:
            # Hydra exits 0 when every job returned; a sweep with failed cases must not.
            raise SystemExit(code)
