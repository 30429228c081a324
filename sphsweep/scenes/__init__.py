"""Scenes: one module a scene, each building a `Case` for a model; picked by name from `SCENES`.

A scene's parameters, their defaults, units and range checks are written once, in its module's
frozen `<Scene>Parameters` dataclass; the app derives its config schema from it (app/config.py)
and conf/scenario/*.yaml only point to it.
"""

from dataclasses import asdict, dataclass, replace
from typing import Any, Callable

from . import dam, hydrostatic, martin_moyce, mms, poiseuille, streams, taylor_green
from .base import Case


def report_viscosity(model, p) -> float:
    """The report's first viscosity, 0.25 (model units): the Fig. 1 scenes' default."""
    return 0.25


@dataclass(frozen=True)
class Scene:
    """A registered scene: its parameter dataclass, builder and size estimate. What a case needs
    (emitters, walls, diagnostics) is in the `Case` the builder returns."""

    name: str
    # The scene's frozen dataclass: every parameter with its default, unit and `check()`.
    schema: type
    builder: Callable[[Any, float, Any], Case]  # (model, μ, parameters) -> Case
    # (model, parameters) -> {dx, fit, n_fluid, n_wall}: what the builder will allocate, estimated
    # without building it (the app refuses a case too large or too coarse before any compute).
    estimator: Callable[[Any, Any], dict]
    summary: str
    # μ when `viscosity` is not given, (model, parameters) -> model units: 0.25 for the Fig. 1
    # scenes, water for martin_moyce, from the Reynolds number for the periodic flows.
    viscosity: Callable[[Any, Any], float] = report_viscosity
    validation: bool = False  # has a reference solution and error measures

    @property
    def defaults(self) -> dict:
        """The default parameters, by name."""
        return asdict(self.schema())

    def parameters(self, p=None, /, **changes):
        """`p` (default: the defaults) with `changes` by name; an unknown name is a TypeError."""
        return replace(self.schema() if p is None else p, **changes)

    def build(self, model, mu: float, p=None, /, **changes) -> Case:
        """The case for `model` at dynamic viscosity mu: `build(model, mu, n_particles=200)`."""
        return self.builder(model, mu, self.parameters(p, **changes))

    def size(self, model, p=None, /, **changes) -> dict:
        """What `build` would allocate, without building it (see `estimator`)."""
        return self.estimator(model, self.parameters(p, **changes))

    def default_viscosity(self, model, p=None, /, **changes) -> float:
        """μ when `viscosity` is not given (model units)."""
        return self.viscosity(model, self.parameters(p, **changes))


SCENES: dict[str, Scene] = {s.name: s for s in (
    Scene("dam", dam.DamParameters, dam.build, dam.size, "dam break against the left wall"),
    Scene("single_stream", streams.SingleStreamParameters, streams.build_single, streams.size,
          "one stream pouring into a tank"),
    Scene("multi_stream", streams.MultiStreamParameters, streams.build_multi, streams.size,
          "three streams at different places and times"),
    Scene("martin_moyce", martin_moyce.MartinMoyceParameters, martin_moyce.build, martin_moyce.size,
          "dam break against Martin & Moyce (1952)", martin_moyce.default_viscosity, True),
    Scene("hydrostatic", hydrostatic.HydrostaticParameters, hydrostatic.build, hydrostatic.size,
          "tank at rest against rho0 g (H - y)", validation=True),
    Scene("taylor_green", taylor_green.TaylorGreenParameters, taylor_green.build, taylor_green.size,
          "periodic decaying vortex against the exact solution", taylor_green.default_viscosity,
          True),
    Scene("poiseuille", poiseuille.PoiseuilleParameters, poiseuille.build, poiseuille.size,
          "channel start-up flow against the series solution", poiseuille.default_viscosity, True),
    Scene("mms", mms.MmsParameters, mms.build, mms.size,
          "manufactured steady flow against its exact solution",
          mms.default_viscosity, True),
)}


def get_scene(name: str) -> Scene:
    """The scene registered as `name`."""
    try:
        return SCENES[name]
    except KeyError:
        raise ValueError(f"scenario: unknown value {name!r}; allowed: {sorted(SCENES)}") from None
