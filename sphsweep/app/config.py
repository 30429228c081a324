"""Structured configs: the schemas of every key, with their ranges, checked before any compute.

Hydra composes YAML from conf/; `validate` merges it onto these dataclasses (so a wrong type or an
unknown key, also one added with `+`, is refused) and checks ranges. Each refusal is one line that
names the key, the value and what is allowed.

The model's schema is made from the core's `Model`, each scene's from its parameter dataclass
(sphsweep/scenes/<scene>.py), so neither is written twice; `register` hands the scenes' defaults
to Hydra for conf/scenario/*.yaml and conf/config.yaml to point to.
"""

import functools
import logging
import math
from dataclasses import MISSING as NO_DEFAULT
from dataclasses import asdict, dataclass, field, fields, make_dataclass
from typing import Any, Optional, get_origin, get_type_hints

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from ..checks import ConfigError, at_least, one_of, positive
from ..core.models import MODELS, Model
from ..core.params import (AV_SWITCHES, BOUNDARIES, DENSITY_FORMS, EOS, INTEGRATORS, OPERATORS, PRESSURE_FORMS, TIMESTEPS,
                           VISCOSITY_FORMS)
from ..core.kernels import KERNELS
from ..scenes import SCENES, Scene

# Memory per fluid particle of a case. Measured (peak RSS growth of a wcsph dam, solver built and
# stepped): 480 B per fluid particle at 200,000 (wall particles included), about 200 B at the
# margin; 1,200 B leaves room for the diagnostics, snapshots and recording buffers.
BYTES_PER_PARTICLE = 1200


def memory_bytes() -> int:
    """Physical memory of this machine (bytes)."""
    import os

    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 8 << 30


MAX_PARTICLES = memory_bytes() // 2 // BYTES_PER_PARTICLE


def _model_fields():
    """ModelConfig's fields: every field of the core's `Model` (bar its notes), with its type and
    the wcsph default, so the schema cannot lack one (`viscosity` is called `viscosity_form` here:
    the top-level `viscosity` is μ)."""
    out = []
    for f in fields(Model):
        if f.name == "notes":
            continue
        name = "viscosity_form" if f.name == "viscosity" else f.name
        default = "wcsph" if f.name == "name" else f.default
        out.append((name, f.type, field(default=default)))
    return out


@functools.lru_cache(maxsize=256)
def linear_cfl_edge(kernel: str, h_over_dx: float, integrator: str, pressure: str, delta: float,
                    av_alpha: float, delta_gradient: bool, operators: str) -> float:
    """The linear (von Neumann) stability edge of wcsph's scheme (continuity density) as a CFL
    number dt·c/h: the inviscid fluid on a lattice at rest, analysis/stability_theory.py. With the
    Wendland kernel at h = 3 dx, δ = 0.1 and α = 0.02: verlet 0.606 (δ-SPH's gradient form) and
    0.669 (Molteni & Colagrossi's); leapfrog and symplectic Euler 0.0404 and 0.122
    (docs/stability.md, "The linear analysis with δ-SPH's gradient form"). inf where no step up
    to 100 h/c grows, nan for a pairing the analysis does not model."""
    from ..analysis.stability_theory import model_step_limit

    # Only the fields the analysis reads; cached on them, so that a sweep over the others (the
    # stability map's 216 cases) analyses once.
    model = MODELS["wcsph"].with_(kernel=kernel, h_over_dx=float(h_over_dx), integrator=integrator,
                                  density="continuity", pressure=pressure, delta=delta,
                                  av_alpha=av_alpha, delta_gradient=delta_gradient, operators=operators)
    return model_step_limit(model, h=float(h_over_dx), dx=1.0, volume=1.0, c=1.0, nu=0.0) / float(h_over_dx)

_ModelFields = make_dataclass("_ModelFields", _model_fields())


@dataclass
class ModelConfig(_ModelFields):
    """`model=paper|wcsph`: a preset's values, every one of them (conf/model/*.yaml), any field
    overridden on the command line. The schema (types, ranges) of every model.* key."""

    def check(self):
        one_of("model.name", self.name, MODELS, allow_none=False)
        one_of("model.kernel", self.kernel, KERNELS, allow_none=False)
        one_of("model.eos", self.eos, EOS, allow_none=False)
        one_of("model.density", self.density, DENSITY_FORMS, allow_none=False)
        one_of("model.pressure", self.pressure, PRESSURE_FORMS, allow_none=False)
        one_of("model.operators", self.operators, OPERATORS, allow_none=False)
        one_of("model.av_switch", self.av_switch, AV_SWITCHES, allow_none=False)
        one_of("model.viscosity_form", self.viscosity_form, VISCOSITY_FORMS, allow_none=False)
        one_of("model.integrator", self.integrator, INTEGRATORS, allow_none=False)
        one_of("model.boundary", self.boundary, BOUNDARIES, allow_none=False)
        one_of("model.timestep", self.timestep, TIMESTEPS, allow_none=False)
        for k in ("h_over_dx", "length_scale", "rho0", "gravity", "c0_factor", "gamma", "cfl",
                  "visc_number", "force_number", "safety", "guard_speed_factor"):
            positive(f"model.{k}", getattr(self, k))
        if not 1.0 <= self.h_over_dx <= 5.0:
            raise ConfigError("model.h_over_dx", self.h_over_dx, "1 to 5 spacings")
        for k in ("gas_k", "av_alpha", "delta", "shifting", "wall_repulsion", "wall_damp", "floor_damp",
                  "v_max", "velocity_damp", "dt", "guard_density", "guard_density_mach", "guard_energy"):
            at_least(f"model.{k}", getattr(self, k), 0.0)
        at_least("model.reorder_every", self.reorder_every, 0)
        if self.timestep == "fixed" and not self.dt > 0:
            raise ConfigError("model.dt", self.dt, "a step > 0 (s) when model.timestep=fixed")
        if self.eos == "ideal_gas" and not self.gas_k > 0:
            # p = k (ρ − ρ0) with k = 0 is no pressure and no sound speed: nothing limits the step.
            raise ConfigError("model.gas_k", self.gas_k,
                              "a stiffness > 0 with model.eos=ideal_gas (the paper preset's is 0.005)")
        if self.delta_gradient and self.delta_hydrostatic:
            raise ConfigError("model.delta_hydrostatic", self.delta_hydrostatic,
                              "false with model.delta_gradient=true (the gradient form takes the "
                              "hydrostatic difference out of the pairs that do not take the gradients)")
        if self.integrator == "verlet" and self.density != "continuity":
            raise ConfigError("model.integrator", self.integrator,
                              f"one of {sorted(set(INTEGRATORS) - {'verlet'})} with "
                              f"model.density={self.density} (verlet integrates the continuity density)")
        if self.timestep == "adaptive" and self.eos == "tait" and self.density == "continuity":
            edge = linear_cfl_edge(self.kernel, self.h_over_dx, self.integrator, self.pressure,
                                   self.delta, self.av_alpha, self.delta_gradient, self.operators)
            if self.cfl * self.safety > edge:
                # A warning, not a refusal: the stability map runs such cases on purpose.
                hint = ("; +solver=wcsph_%s sets a step within it" % (
                    "leapfrog" if self.integrator == "leapfrog" else "symplectic")
                    if self.integrator in ("leapfrog", "symplectic_euler") else "")
                logging.getLogger("sphsweep").warning(
                    "model.cfl=%g × model.safety=%g with model.integrator=%s and model.delta_gradient=%s "
                    "is past its linear stability edge, CFL %.3g (docs/stability.md)%s",
                    self.cfl, self.safety, self.integrator, str(self.delta_gradient).lower(), edge, hint)

    def build(self) -> Model:
        """The core `Model` these values describe (the preset's notes kept)."""
        values = {("viscosity" if k == "viscosity_form" else k): v for k, v in asdict(self).items()}
        return MODELS[self.name].with_(**values)


def _scene_fields(scene: Scene) -> list:
    """A scene's schema fields: `name` (the scene's), then every field of its parameter dataclass
    with its type and default, so the schema cannot differ from the scene."""
    hints = get_type_hints(scene.schema)
    out = [("name", str, field(default=scene.name))]
    for f in fields(scene.schema):
        if f.default is NO_DEFAULT:
            raise TypeError(f"{scene.schema.__name__}.{f.name}: every scene parameter needs a default")
        if get_origin(hints[f.name]) is tuple:
            # OmegaConf has no tuples. An untyped list, as the schema had before the scenes
            # owned it: a typed List[float] would turn scenario.start=[0,1] into [0.0, 1.0],
            # another resolved config and so another result key for the same case.
            out.append((f.name, list, field(default_factory=functools.partial(list, f.default))))
        else:
            out.append((f.name, hints[f.name], field(default=f.default)))
    return out


# DamConfig, SingleStreamConfig, ...: the names OmegaConf's messages give for scenario.* keys.
SCENE_SCHEMAS = {name: make_dataclass(scene.schema.__name__.replace("Parameters", "Config"),
                                      _scene_fields(scene))
                 for name, scene in SCENES.items()}


# A case's outputs are kept in memory until it ends (one record of diagnostics each, ~1 kB with
# the recording's buffers): 100,000 is 20 times the densest sweep we run and still small.
MAX_OUTPUTS = 100_000
MAX_DURATION = 1e4  # in the scene's time unit (√(L/g), L/U or L²/ν): far past any steady state
MIN_FLUID = 4  # fewer is not a fluid: no particle would have a neighbour on each side


def check_common(sc):
    """The limits every scene shares: this machine's memory and the outputs a case keeps.
    (Each scene's own ranges are its parameter dataclass's `check`.)"""
    if not (isinstance(sc.n_particles, int) and MIN_FLUID <= sc.n_particles <= MAX_PARTICLES):
        raise ConfigError("scenario.n_particles", sc.n_particles,
                          f"an integer from {MIN_FLUID} to {MAX_PARTICLES:,} (about {BYTES_PER_PARTICLE} B each "
                          f"must fit in half of this machine's {memory_bytes() / 2**30:.0f} GiB)")
    positive("scenario.spacing", sc.spacing, allow_none=True)
    positive("scenario.duration", sc.duration)
    if sc.duration > MAX_DURATION:
        raise ConfigError("scenario.duration", sc.duration, f"at most {MAX_DURATION:g} (the scene's time unit)")
    positive("scenario.output_every", sc.output_every)
    if sc.output_every > sc.duration:
        raise ConfigError("scenario.output_every", sc.output_every,
                          f"at most scenario.duration={sc.duration}")
    if sc.duration / sc.output_every > MAX_OUTPUTS:
        raise ConfigError("scenario.output_every", sc.output_every,
                          f"at least scenario.duration / {MAX_OUTPUTS:,} = {sc.duration / MAX_OUTPUTS:.3g} "
                          f"(at most {MAX_OUTPUTS:,} outputs a case)")


def check_size(name: str, model: Model, sc, snapshots: int) -> None:
    """Refuse, from the scene's own estimate and before anything is allocated, a case too large
    for this machine, a spacing too coarse for the scene, or more snapshots than outputs.
    sc: the scene's parameters (its dataclass, sphsweep/scenes/)."""
    est = SCENES[name].size(model, sc)
    key, value = ("scenario.spacing", sc.spacing) if sc.spacing is not None else \
        ("scenario.n_particles", sc.n_particles)
    if sc.spacing is not None and not est["dx"] <= est["fit"] / 2:
        raise ConfigError(key, value, f"at most {est['fit'] / 2:.4g} (two spacings across the "
                          f"scene's {est['fit']:.4g}, in the model's length unit)")
    if not est["n_fluid"] >= MIN_FLUID:
        raise ConfigError(key, value, f"a spacing that gives at least {MIN_FLUID} fluid particles "
                          f"(this one gives about {est['n_fluid']:.3g})")
    total = est["n_fluid"] + est["n_wall"]
    if not total <= MAX_PARTICLES:
        raise ConfigError(key, value, f"a case of at most {MAX_PARTICLES:,} particles on this "
                          f"machine (this one: about {total:.3g}, {est['n_fluid']:.3g} fluid + "
                          f"{est['n_wall']:.3g} wall)")
    n_out = int(sc.duration / sc.output_every) + 1
    if snapshots > n_out:
        raise ConfigError("snapshots", snapshots, f"1 to {n_out} (one a output at most)")
    snap_bytes = snapshots * est["n_fluid"] * 3 * 8
    if snap_bytes > memory_bytes() / 4:
        raise ConfigError("snapshots", snapshots, f"at most {int(memory_bytes() / 4 / (24 * est['n_fluid'])):,} "
                          f"at {est['n_fluid']:.3g} fluid particles (a quarter of this machine's memory)")


@dataclass
class AppConfig:
    """The whole of one case. scenario.*: in the scene's units (its parameter dataclass)."""

    scenario: Any = MISSING
    model: ModelConfig = field(default_factory=ModelConfig)
    # dynamic viscosity μ (Pa·s for wcsph; the report's units for paper); None: the scene's own
    # (0.25 for the Fig. 1 scenes, water for martin_moyce, from scenario.reynolds for the periodic flows)
    viscosity: Optional[float] = None
    recording: bool = True  # write particles.rrd
    record_every: int = 1  # log every k-th output to the recording
    snapshots: int = 4  # particle snapshots kept in diagnostics.nc (evenly over the run)
    threads: int = 1  # numba threads per case
    overwrite: bool = False  # rerun a case already completed (or diverged) with the same config
    progress: bool = True  # a progress bar per case (off a terminal: a log line at most every 10 s)
    inject_fault: str = "none"  # for testing failure isolation: none | raise | diverge
    # A stability sweep (+experiment=stability): diverged cases are its results, so the gather
    # exits 0 unless a case failed, and draws the stability map (analysis/stability_maps.py).
    expect_divergence: bool = False


FAULTS = ("none", "raise", "diverge")


@dataclass(frozen=True)
class RunConfig:
    """A validated case: the core model, the scene name and parameters, the app's switches."""

    scene: str
    scene_params: dict
    model: Any
    model_config: dict
    viscosity: float
    recording: bool
    record_every: int
    snapshots: int
    threads: int
    overwrite: bool
    progress: bool
    inject_fault: str

    def resolved(self) -> dict:
        """Every value that determines this case's results, resolved (no nulls, no presets by
        name only): the scene and all its parameters, every field of the model, μ, what is
        written. The run switches (SWITCHES) are left out: they change how a case runs, not what
        it computes. This is what a finished case is keyed on (with the sources and versions:
        app/provenance.py) and what diagnostics.nc stores as `resolved`."""
        model = {k: v for k, v in asdict(self.model).items() if k != "notes"}
        return dict(scenario=self.scene, scene_params={k: list(v) if isinstance(v, tuple) else v
                                                       for k, v in self.scene_params.items()},
                    model=model, viscosity=self.viscosity, recording=self.recording,
                    record_every=self.record_every, snapshots=self.snapshots,
                    inject_fault=self.inject_fault)


# Keys that change how a case runs but not what it computes: they neither name a case's folder
# nor key its results, so a re-run with overwrite=true or progress=false reuses (or replaces) the
# same case. threads: every pass gives the same numbers on any thread count (the scan combines
# its chunks in order; the pair passes write each particle from one thread).
SWITCHES = ("overwrite", "progress", "threads", "expect_divergence")


def _format(e: OmegaConfBaseException, prefix: str = "") -> str:
    key = getattr(e, "full_key", None) or ""
    msg = str(e).splitlines()[0] if str(e) else type(e).__name__
    return f"{prefix}{key}: {msg}" if key else f"{prefix}{msg}"


def validate(cfg: DictConfig) -> RunConfig:
    """Check a composed config and turn it into a `RunConfig`, or raise ConfigError / ValueError."""
    name = OmegaConf.select(cfg, "scenario.name", default=None)
    if name is None:
        raise ConfigError("scenario", None, "+scenario=" + "|".join(sorted(SCENES))
                          + " (or +experiment=fig1)")
    raw = OmegaConf.to_container(cfg, resolve=True)
    # Keys left null in conf/config.yaml's scenario node were not given.
    scen = {k: v for k, v in raw.pop("scenario").items() if v is not None}
    if name not in SCENE_SCHEMAS:
        raise ConfigError("scenario", name, "one of " + str(sorted(SCENES)))
    try:
        app = OmegaConf.merge(OmegaConf.structured(AppConfig), raw)
    except OmegaConfBaseException as e:
        raise ValueError(_format(e)) from None
    try:
        sc = OmegaConf.merge(OmegaConf.structured(SCENE_SCHEMAS[name]), scen)
    except OmegaConfBaseException as e:
        raise ValueError(_format(e, "scenario.")) from None
    sc = OmegaConf.to_object(sc)
    mc = OmegaConf.to_object(app.model)
    check_common(sc)
    scene = SCENES[name]
    values = {f.name: getattr(sc, f.name) for f in fields(sc) if f.name != "name"}
    sc = scene.parameters(**{k: tuple(v) if isinstance(v, list) else v for k, v in values.items()})
    sc.check()
    mc.check()
    at_least("snapshots", app.snapshots, 1)
    model = mc.build()
    check_size(name, model, sc, app.snapshots)
    v = app.viscosity
    if v is None:
        v = scene.default_viscosity(model, sc)
    if not (math.isfinite(v) and 0.0 <= v <= 1e4):
        raise ConfigError("viscosity", v, "a dynamic viscosity from 0 to 1e4 (Pa·s)")
    at_least("record_every", app.record_every, 1)
    if not 1 <= app.threads <= 256:
        raise ConfigError("threads", app.threads, "1 to 256")
    one_of("inject_fault", app.inject_fault, FAULTS, allow_none=False)
    return RunConfig(scene=name, scene_params=asdict(sc), model=model, model_config=asdict(mc),
                     viscosity=float(v), recording=bool(app.recording),
                     record_every=int(app.record_every), snapshots=int(app.snapshots),
                     threads=int(app.threads), overwrite=bool(app.overwrite),
                     progress=bool(app.progress), inject_fault=app.inject_fault)


def register() -> None:
    """Hand the scenes' defaults to Hydra, from their parameter dataclasses: `scene_defaults/<scene>`
    (what conf/scenario/<scene>.yaml loads) and `scenario_keys`, every key of every scene left
    null (what conf/config.yaml loads, so that scenario.<key>=... can be set in a sweep over
    scenes before Hydra knows the scene).

    Plain values, not the typed schema: composition stays as untyped as it was, so every wrong
    type or value is still refused by `validate`, in its one line and exit status 2."""
    cs = ConfigStore.instance()
    for name, schema in SCENE_SCHEMAS.items():
        cs.store(group="scene_defaults", name=name,
                 node=OmegaConf.to_container(OmegaConf.structured(schema)))
    # The keys every scene has first, then the others as the scenes introduce them: the order
    # conf/config.yaml wrote them in by hand.
    names = [[f.name for f in fields(schema)] for schema in SCENE_SCHEMAS.values()]
    common = [k for k in names[0] if all(k in n for n in names)]
    keys = dict.fromkeys(common + [k for n in names for k in n])
    cs.store(name="scenario_keys", node={"scenario": keys})


register()
