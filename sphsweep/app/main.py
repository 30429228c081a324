"""`python -m sphsweep`: Hydra composes conf/ into cases; each runs through `run.run_case`.

    python -m sphsweep +scenario=dam viscosity=0.25,2.5 -m
    python -m sphsweep +experiment=fig1
"""

import logging
import sys
from pathlib import Path

import hydra
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from .config import ConfigError, ModelConfig, validate
from .run import CaseInterrupted, check_interrupted, install_signal_handlers, run_case

log = logging.getLogger("sphsweep")

# The model group's schema: conf/model/*.yaml start from it, so every model.* key is typed.
ConfigStore.instance().store(group="model", name="model_schema", node=ModelConfig)

CONF = str(Path(__file__).resolve().parents[2] / "conf")
EXCLUDED = {"scenario", "experiment"}


def sweep_coords(cfg: DictConfig, run, overrides: list[str]) -> dict:
    """The case's coordinates: scenario, viscosity, model, and every other key set on the command line."""
    coords = {"scenario": run.scene, "viscosity": run.viscosity, "model": run.model.name}
    for o in overrides:
        key = o.split("=", 1)[0].lstrip("+~")
        if key in EXCLUDED or key in coords or key.startswith("hydra"):
            continue
        if key == "model.name":
            continue
        value = OmegaConf.select(cfg, key)
        if value is None and "=" in o:
            # A config-group choice that writes elsewhere (+solver=wcsph_h3): its name is the coordinate.
            value = o.split("=", 1)[1]
        if isinstance(value, (int, float, str, bool)):
            coords[key.replace(".", "_")] = value if not isinstance(value, bool) else int(value)
    return coords


def preflight(argv: list[str]) -> None:
    """Refuse, before Hydra starts, an output folder that is an existing file (Hydra's own error
    is a traceback from mkdir)."""
    for arg in argv:
        for key in ("hydra.run.dir", "hydra.sweep.dir"):
            if arg.startswith(key + "="):
                value = arg.split("=", 1)[1]
                if Path(value).exists() and not Path(value).is_dir():
                    print(f"sphsweep: error: {key}={value!r} is not allowed; allowed: a folder "
                          "(that one is a file)", file=sys.stderr)
                    sys.exit(2)


def cli() -> None:
    """The console entry point: `python -m sphsweep ...`."""
    preflight(sys.argv[1:])
    install_signal_handlers()
    try:
        main()
        # Under joblib the cases run in workers that finish what they started; say so anyway.
        check_interrupted()
    except CaseInterrupted as e:
        print(f"sphsweep: {e}: the case in progress was left unfinished (only temporary files); "
              "run the same command again to resume", file=sys.stderr)
        sys.exit(128 + e.signum)


@hydra.main(version_base="1.3", config_path=CONF, config_name="config")
def main(cfg: DictConfig):
    try:
        run = validate(cfg)
    except (ConfigError, ValueError) as e:
        print(f"sphsweep: error: {e}", file=sys.stderr)
        sys.exit(2)
    check_interrupted()
    hc = HydraConfig.get()
    out = Path(hc.runtime.output_dir)
    overrides = list(hc.overrides.task)
    coords = sweep_coords(cfg, run, overrides)
    name = "/".join([run.scene] + [o.lstrip("+") for o in overrides
                                   if o.split("=", 1)[0].lstrip("+~") not in EXCLUDED]) or run.scene
    log.info("case %s -> %s", name, out)
    res = run_case(run, out, name, coords, OmegaConf.to_yaml(cfg, resolve=True))
    log.info("case %s: %s %s (t=%.4g, %d steps, %.1f s)", name, res.status, res.reason, res.t_end,
             res.steps, res.wall_s)
    return res.status
