"""Scenes: one module a scene, each building a `Case` for a model; picked by name from `SCENES`."""

from dataclasses import dataclass
from typing import Callable

from . import dam, streams
from .base import Case


@dataclass(frozen=True)
class Scene:
    """A registered scene: its builder and its parameters with defaults. What a case needs
    (emitters, walls, diagnostics) is in the `Case` the builder returns."""

    name: str
    build: Callable[..., Case]
    defaults: dict
    summary: str


SCENES: dict[str, Scene] = {
    "dam": Scene("dam", dam.build, dam.DEFAULTS, "dam break against the left wall"),
    "single_stream": Scene("single_stream", streams.build_single, streams.SINGLE_DEFAULTS,
                           "one stream pouring into a tank"),
    "multi_stream": Scene("multi_stream", streams.build_multi, streams.MULTI_DEFAULTS,
                          "three streams at different places and times"),
}


def get_scene(name: str) -> Scene:
    """The scene registered as `name`."""
    try:
        return SCENES[name]
    except KeyError:
        raise ValueError(f"scenario: unknown value {name!r}; allowed: {sorted(SCENES)}") from None
