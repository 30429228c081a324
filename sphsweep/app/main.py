"""`python -m sphsweep`: Hydra composes conf/ into cases; each runs through `run.run_case`.

    python -m sphsweep +scenario=dam viscosity=0.25,2.5 -m
    python -m sphsweep +experiment=fig1

A case's folder (hydra.sweep.subdir) and its coordinates in the gathered sweep are named by the
keys set on the command line that change its results, with their values written one way
(`viscosity=1` and `viscosity=1.0` are one case; `overwrite`, `progress`, `threads` name nothing:
config.SWITCHES). Exit status: 0 when every case completed (or diverged in a sweep that expects
it), 1 when a case failed or diverged, 2 for a refused input, 128 + the signal when interrupted.
"""

import hashlib
import logging
import os
import sys
from pathlib import Path

import hydra
import yaml
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from ..io.manifest import ENV as SWEEP_ENV
from ..io.manifest import Membership
from . import help as _help  # noqa: F401 - registers the --help resolver (conf/config.yaml)
from .config import SWITCHES, ConfigError, validate
from .run import (CaseInterrupted, check_interrupted, install_signal_handlers, received_signal,
                  run_case)

log = logging.getLogger("sphsweep")

CONF = str(Path(__file__).resolve().parents[2] / "conf")
EXCLUDED = {"scenario", "experiment"}
# A folder name is at most 255 bytes on the file systems we know; a longer case name is cut and
# ends with a hash of the whole, so it stays unique.
MAX_NAME = 200


def canonical(value) -> str:
    """One text for one value: numbers as the shortest float text without a trailing .0 (1, 1.0
    and 1e0 are '1'), booleans lower case, lists bracketed, path separators replaced."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        f = float(value)
        if f.is_integer() and abs(f) < 1e15:
            return str(int(f))
        return repr(f)
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(canonical(v) for v in value) + "]"
    if value is None:
        return "null"
    return str(value).replace("/", "_").replace(os.sep, "_")


def parse_value(text: str):
    """An override's value as Hydra reads the simple ones (numbers, booleans, lists, strings)."""
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        return text


def naming_items(overrides) -> list[tuple[str, object]]:
    """(key, value) of the overrides that name a case, sorted by key: not the scenario (the folder
    above), not experiment, not hydra.*, not the run switches."""
    items = {}
    for o in overrides:
        if "=" not in o:
            continue
        key, text = o.split("=", 1)
        key = key.lstrip("+~")
        if key in EXCLUDED or key in SWITCHES or key.startswith("hydra"):
            continue
        items[key] = parse_value(text)
    return sorted(items.items())


def case_name(overrides) -> str:
    """The case's folder name within its scenario folder: `key=value,...` of naming_items."""
    name = ",".join(f"{k}={canonical(v)}" for k, v in naming_items(overrides)) or "default"
    if len(name.encode()) > MAX_NAME:
        digest = hashlib.sha256(name.encode()).hexdigest()[:12]
        name = name.encode()[:MAX_NAME - 13].decode(errors="ignore") + "-" + digest
    return name


# conf/config.yaml: hydra.sweep.subdir: ${scenario.name}/${sphsweep_case:${hydra:overrides.task}}
OmegaConf.register_new_resolver("sphsweep_case", lambda overrides: case_name(list(overrides)),
                                replace=True)


def sweep_coords(cfg: DictConfig, run, overrides: list[str]) -> dict:
    """The case's coordinates: scenario, viscosity, model, and every other key that names it,
    with the validated (typed) value: a list becomes its text, a bool 0 or 1."""
    coords = {"scenario": run.scene, "viscosity": run.viscosity, "model": run.model.name}
    for key, raw in naming_items(overrides):
        if key in coords or key == "model.name":
            continue
        if key.startswith("scenario."):
            value = run.scene_params.get(key.split(".", 1)[1], raw)
        elif key.startswith("model."):
            value = run.model_config.get(key.split(".", 1)[1], raw)
        else:
            value = OmegaConf.select(cfg, key)
            if value is None:
                # A config-group choice that writes elsewhere (+solver=wcsph_h25): its name.
                value = raw
            elif OmegaConf.is_config(value):
                value = OmegaConf.to_container(value, resolve=True)
        if isinstance(value, (list, tuple)):
            value = canonical(list(value))
        elif isinstance(value, bool):
            value = int(value)
        elif not isinstance(value, (int, float, str)):
            value = canonical(value)
        coords[key.replace(".", "_")] = value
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


def validate_or_exit(cfg: DictConfig):
    """The validated case (config.RunConfig), or its refusal in one line and exit status 2.

    A single run is checked once before Hydra makes its folder (callbacks.RefuseBadInput), so a
    refused run leaves no empty outputs/<date>/<time>/ behind; every job is checked again here."""
    try:
        return validate(cfg)
    except (ConfigError, ValueError) as e:
        print(f"sphsweep: error: {e}", file=sys.stderr)
        sys.exit(2)


# What the single run (no -m) ended with, for cli's exit status (hydra.main returns nothing).
_OUTCOME: dict = {}
# Where the process is, for the message on an interrupt: "case" or "gather" (callbacks.py).
PHASE = {"now": "case"}


def cli() -> None:
    """The console entry point: `python -m sphsweep ...`."""
    preflight(sys.argv[1:])
    install_signal_handlers()
    try:
        try:
            main()
            # Under joblib the cases run in workers that stop at their next output; say so anyway.
            check_interrupted()
        except (Exception, KeyboardInterrupt) as e:
            # Interrupted, whatever the launcher made of it (a worker's CaseInterrupted handed back,
            # joblib's error for a worker that died of the signal): an interruption, not a crash.
            if received_signal() is not None and not isinstance(e, CaseInterrupted):
                raise CaseInterrupted(received_signal()) from None
            raise
    except CaseInterrupted as e:
        if PHASE["now"] == "gather":
            print(f"sphsweep: {e} while gathering the sweep: every case had ended; run "
                  "`python -m sphsweep.analysis.gather <sweep dir>` to gather it", file=sys.stderr)
        else:
            print(f"sphsweep: {e}: the case in progress was left unfinished (only temporary files); "
                  "run the same command again to resume", file=sys.stderr)
        sys.exit(128 + e.signum)
    status = _OUTCOME.get("status")
    if status == "failed" or (status == "diverged" and not _OUTCOME.get("expect_divergence")):
        print(f"sphsweep: the case {status}: {_OUTCOME.get('reason', '')}", file=sys.stderr)
        sys.exit(1)


@hydra.main(version_base="1.3", config_path=CONF, config_name="config")
def main(cfg: DictConfig):
    # In a launcher's worker process too: a stop signal ends the case at its next output.
    install_signal_handlers()
    run = validate_or_exit(cfg)
    check_interrupted()
    hc = HydraConfig.get()
    out = Path(hc.runtime.output_dir)
    overrides = list(hc.overrides.task)
    coords = sweep_coords(cfg, run, overrides)
    name = f"{run.scene}/{case_name(overrides)}"
    membership = None
    sweep_id = os.environ.get(SWEEP_ENV)
    if hc.mode == RunMode.MULTIRUN and sweep_id:
        membership = Membership(Path(hc.sweep.dir), sweep_id, hc.job.num)
    log.info("case %s -> %s", name, out)
    res = run_case(run, out, name, coords, OmegaConf.to_yaml(cfg, resolve=True), membership)
    # The one line a case ends with (off a terminal, a short case logs only this and where it writes).
    log.info("case %s: %s%s (t=%.4g s, %d steps, %.1f s of wall time)", name, res.status,
             f": {res.reason}" if res.reason else "", res.t_end, res.steps, res.wall_s)
    if hc.mode != RunMode.MULTIRUN:
        _OUTCOME.update(status=res.status, reason=res.reason,
                        expect_divergence=bool(cfg.get("expect_divergence", False)))
    return res.status

