"""conf/model/*.yaml hold every value of the core's presets, and the schema has every field."""

from dataclasses import asdict, fields
from pathlib import Path

import pytest
import yaml

from sphsweep.app.config import ModelConfig
from sphsweep.core.models import MODELS, Model

CONF = Path(__file__).resolve().parents[2] / "conf" / "model"


@pytest.mark.parametrize("name", sorted(MODELS))
def test_yaml_preset_equals_the_core_preset(name):
    values = yaml.safe_load((CONF / f"{name}.yaml").read_text())
    core = {k: v for k, v in asdict(MODELS[name]).items() if k != "notes"}
    core["viscosity_form"] = core.pop("viscosity")
    assert values == core
    built = ModelConfig(**values).build()
    assert built == MODELS[name]


def test_schema_has_every_model_field():
    schema = {f.name for f in fields(ModelConfig)}
    model = {("viscosity_form" if f.name == "viscosity" else f.name) for f in fields(Model)} - {"notes"}
    assert schema == model
