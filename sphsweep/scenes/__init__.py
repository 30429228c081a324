"""Scenes: one module a scene, each building a `Case` for a model; picked by name from `SCENES`."""

from dataclasses import dataclass
from typing import Callable

from . import dam, hydrostatic, martin_moyce, poiseuille, streams, taylor_green
from .base import Case


def report_viscosity(model, **_) -> float:
    """The report's first viscosity, 0.25 (model units): the Fig. 1 scenes' default."""
    return 0.25


@dataclass(frozen=True)
class Scene:
    """A registered scene: its builder and its parameters with defaults. What a case needs
    (emitters, walls, diagnostics) is in the `Case` the builder returns."""

    name: str
    build: Callable[..., Case]
    defaults: dict
    summary: str
    # μ when `viscosity` is not given (model, **scene params) -> model units: 0.25 for the Fig. 1
    # scenes, water for martin_moyce, from the Reynolds number for the periodic flows.
    default_viscosity: Callable[..., float] = report_viscosity
    validation: bool = False  # has a reference solution and error measures
    # (model, **scene params) -> {dx, fit, n_fluid, n_wall}: what build will allocate, estimated
    # without building it (the app refuses a case too large or too coarse before any compute).
    size: Callable[..., dict] = None


SCENES: dict[str, Scene] = {
    "dam": Scene("dam", dam.build, dam.DEFAULTS, "dam break against the left wall", size=dam.size),
    "single_stream": Scene("single_stream", streams.build_single, streams.SINGLE_DEFAULTS,
                           "one stream pouring into a tank", size=streams.size),
    "multi_stream": Scene("multi_stream", streams.build_multi, streams.MULTI_DEFAULTS,
                          "three streams at different places and times", size=streams.size),
    "martin_moyce": Scene("martin_moyce", martin_moyce.build, martin_moyce.DEFAULTS,
                          "dam break against Martin & Moyce (1952)", martin_moyce.default_viscosity,
                          True, martin_moyce.size),
    "hydrostatic": Scene("hydrostatic", hydrostatic.build, hydrostatic.DEFAULTS,
                         "tank at rest against rho0 g (H - y)", validation=True,
                         size=hydrostatic.size),
    "taylor_green": Scene("taylor_green", taylor_green.build, taylor_green.DEFAULTS,
                          "periodic decaying vortex against the exact solution",
                          taylor_green.default_viscosity, True, taylor_green.size),
    "poiseuille": Scene("poiseuille", poiseuille.build, poiseuille.DEFAULTS,
                        "channel start-up flow against the series solution",
                        poiseuille.default_viscosity, True, poiseuille.size),
}


def get_scene(name: str) -> Scene:
    """The scene registered as `name`."""
    try:
        return SCENES[name]
    except KeyError:
        raise ValueError(f"scenario: unknown value {name!r}; allowed: {sorted(SCENES)}") from None
