"""Each parameter set has one source: the core's `Model` for model.*, a scene's parameter dataclass
for scenario.*. Hydra composes their defaults and accepts every one of their fields from the
command line (composed in-process: no case runs, no numba compile)."""

from dataclasses import asdict, fields
from pathlib import Path

import pytest
import yaml
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from sphsweep.app.config import SCENE_SCHEMAS, ModelConfig, validate
from sphsweep.core.models import MODELS, Model
from sphsweep.scenes import SCENES

CONF = Path(__file__).resolve().parents[2] / "conf"


@pytest.fixture(scope="module")
def hydra_conf():
    with initialize_config_dir(str(CONF), version_base="1.3"):
        yield


def run(*overrides):
    return validate(compose("config", overrides=list(overrides)))


def arg(key, value) -> str:
    """key=value as typed on the command line (repr round-trips a float exactly)."""
    if isinstance(value, (list, tuple)):
        return f"{key}=[{','.join(repr(v) for v in value)}]"
    if isinstance(value, bool):
        return f"{key}={str(value).lower()}"
    return f"{key}={value!r}" if not isinstance(value, str) else f"{key}={value}"


def as_lists(params: dict) -> dict:
    return {k: list(v) if isinstance(v, tuple) else v for k, v in params.items()}


def other_value(value):
    """A valid value other than a default: every scene's ranges and the wcsph preset's allow
    these (a tenth more for lengths, speeds and times keeps nozzles in the tank, columns below
    the walls and outputs within the run)."""
    if isinstance(value, bool):
        return not value
    if isinstance(value, int):
        return int(value * 1.2) + 1
    if isinstance(value, float):
        return value * 1.1 + 0.01
    if isinstance(value, tuple):
        return [v * 1.1 for v in value]
    return value


def test_every_model_field_is_a_model_config_field():
    model = {("viscosity_form" if f.name == "viscosity" else f.name) for f in fields(Model)} - {"notes"}
    assert model <= {f.name for f in fields(ModelConfig)}


def test_wall_repulsion_from_the_command_line(hydra_conf):
    assert run("+scenario=dam", "model.wall_repulsion=0.2").model.wall_repulsion == 0.2


@pytest.mark.parametrize("name", [f.name for f in fields(Model) if f.name not in ("name", "notes")])
def test_every_model_field_from_the_command_line(hydra_conf, name):
    value = other_value(getattr(MODELS["wcsph"], name))
    key = "viscosity_form" if name == "viscosity" else name
    # delta_hydrostatic=true needs the gradient form off (refused beside it: test_bad_input.py).
    extra = ["model.delta_gradient=false"] if name == "delta_hydrostatic" else []
    got = getattr(run("+scenario=dam", arg(f"model.{key}", value), *extra).model, name)
    assert got == value


@pytest.mark.parametrize("name", sorted(SCENES))
def test_hydra_composes_the_scene_defaults(hydra_conf, name):
    composed = OmegaConf.to_container(compose("config", overrides=[f"+scenario={name}"]).scenario)
    defaults = dict(as_lists(SCENES[name].defaults), name=name)
    # Null: a key of another scene (conf/config.yaml: scenario_keys), or a default of None.
    assert {k: v for k, v in composed.items() if v is not None} == \
        {k: v for k, v in defaults.items() if v is not None}
    assert set(composed) >= set(defaults)
    assert run(f"+scenario={name}").scene_params == SCENES[name].defaults


@pytest.mark.parametrize("name, field", [(s, f.name) for s in sorted(SCENES)
                                         for f in fields(SCENES[s].schema)])
def test_every_scene_field_from_the_command_line(hydra_conf, name, field):
    scene = SCENES[name]
    default = scene.defaults[field]
    # spacing defaults to None (from n_particles): nine tenths of that spacing.
    value = 0.9 * scene.size(MODELS["wcsph"])["dx"] if default is None else other_value(default)
    got = run(f"+scenario={name}", arg(f"scenario.{field}", value)).scene_params[field]
    assert got == (tuple(value) if isinstance(value, list) else value)


@pytest.mark.parametrize("name", sorted(SCENES))
def test_schema_is_the_scene_dataclass(name):
    schema = asdict(SCENE_SCHEMAS[name]())
    assert schema.pop("name") == name
    assert schema == as_lists(SCENES[name].defaults)


@pytest.mark.parametrize("path", sorted((CONF / "scenario").glob("*.yaml")), ids=lambda p: p.stem)
def test_scenario_files_hold_no_values(path):
    assert path.stem in SCENES
    assert set(yaml.safe_load(path.read_text())) == {"defaults"}


def test_a_step_past_the_linear_edge_is_warned_not_refused(hydra_conf, caplog):
    # wcsph's CFL number 0.5 is verlet's. leapfrog's linear edge is CFL 0.122 with Molteni &
    # Colagrossi's δ-SPH and 0.040 with the gradient form (wcsph's default), verlet's 0.606 with it
    # (analysis/stability_theory.py; docs/stability.md).
    with caplog.at_level("WARNING", logger="sphsweep"):
        cfg = run("+scenario=dam", "model.integrator=leapfrog")
    assert cfg.model.integrator == "leapfrog" and cfg.model.cfl == 0.5
    assert "past its linear stability edge, CFL 0.0404" in caplog.text
    assert "+solver=wcsph_leapfrog" in caplog.text
    caplog.clear()
    with caplog.at_level("WARNING", logger="sphsweep"):
        cfg = run("+scenario=dam", "+solver=wcsph_leapfrog")
        assert cfg.model.cfl == 0.12 and not cfg.model.delta_gradient and cfg.model.delta_hydrostatic
        assert cfg.model.clamp_pressure
        cfg = run("+scenario=dam", "+solver=wcsph_symplectic")
        assert cfg.model.cfl == 0.12 and not cfg.model.delta_gradient and cfg.model.clamp_pressure
        run("+scenario=dam")
        run("+scenario=dam", "model.safety=1.15")  # verlet: 0.575 < 0.606
    assert "stability edge" not in caplog.text
    # The stability map's first failures above safety 1 (four cells at 1.25, docs/stability.md)
    # lie past verlet's edge: warned.
    with caplog.at_level("WARNING", logger="sphsweep"):
        run("+scenario=dam", "model.safety=1.25")
    assert "past its linear stability edge, CFL 0.606" in caplog.text
