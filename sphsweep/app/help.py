"""`python -m sphsweep --help`: the scenes, models, experiments and keys, each key with its units.

Every line is read from where the thing is defined, so the help cannot drift from it: the scenes
and their one-line summaries from `scenes.SCENES`, a scene's keys with their defaults and units
from the comments of its parameter dataclass (sphsweep/scenes/<scene>.py), the run keys from
conf/config.yaml and the model keys from conf/model/<model>.yaml (each key's trailing comment),
the experiments and solver variants from the first comment line of their conf/ files, the
choices of a model key from the core's registries. conf/config.yaml hands this text to Hydra as
its help template (`hydra.help.template`, through the `sphsweep_help` resolver registered here);
Hydra's own options stay under `--hydra-help`.

The internal config group `scene_defaults` (app/config.py: register) is not listed: it holds the
scenes' defaults for conf/scenario/*.yaml to load and is no choice of the user's.
"""

import inspect
import re
import shutil
import textwrap
from dataclasses import fields
from pathlib import Path

from omegaconf import OmegaConf

from ..core.kernels import KERNELS
from ..core.models import MODELS
from ..core.params import (AV_SWITCHES, BOUNDARIES, DENSITY_FORMS, EOS, INTEGRATORS, OPERATORS,
                           PRESSURE_FORMS, TIMESTEPS, VISCOSITY_FORMS)
from ..scenes import SCENES

CONF = Path(__file__).resolve().parents[2] / "conf"

# The model keys whose value is one of a registry's names: the help lists the names.
CHOICES = {"kernel": KERNELS, "eos": EOS, "density": DENSITY_FORMS, "pressure": PRESSURE_FORMS,
           "viscosity_form": VISCOSITY_FORMS, "integrator": INTEGRATORS, "boundary": BOUNDARIES,
           "timestep": TIMESTEPS, "operators": OPERATORS, "av_switch": AV_SWITCHES}

MODEL_SUMMARY = {
    "wcsph": "weakly compressible SPH in SI units (m, s, kg/m³, Pa·s): Tait, δ-SPH, Wendland C2, "
             "Störmer–Verlet, wall particles",
    "paper": "the report's model as printed, its defects mended (the report's units: width 5, "
             "g = 9.81/1000, ρ0 = 1)",
}

WIDTH = 100  # at most; narrower on a narrower terminal


def _yaml_comments(path: Path, stop: str | None = None) -> dict[str, tuple[str, str]]:
    """{key: (value text, comment)} of the top-level `key: value  # comment` lines of a YAML file,
    a comment continued on the indented comment-only lines under it; up to the key `stop`."""
    out: dict[str, tuple[str, str]] = {}
    last = None
    for line in path.read_text().splitlines():
        m = re.match(r"^(\w+):\s*([^#]*?)\s*(?:#\s?(.*))?$", line)
        if m:
            if m.group(1) == stop:
                break
            last = m.group(1)
            out[last] = (m.group(2), (m.group(3) or "").strip())
            continue
        c = re.match(r"^\s+#\s?(.*)$", line)
        if c and last is not None and out[last][1]:
            out[last] = (out[last][0], out[last][1] + " " + c.group(1).strip())
        else:
            last = None
    return out


def _first_comment(path: Path) -> str:
    """The first sentence of a conf file's opening comment (not its `# @package` line): comment
    lines joined until one ends with a full stop, stopping at an indented example line."""
    words: list[str] = []
    for line in path.read_text().splitlines():
        if not line.startswith("#"):
            break
        text = line[1:]
        if "@package" in text:
            continue
        if text.startswith("   ") or not text.strip():
            break
        words.append(text.strip())
        if text.rstrip().endswith("."):
            break
    return " ".join(words)


def field_docs(schema: type) -> dict[str, str]:
    """{field: its comment} from a parameter dataclass's source: the comment at the end of the
    field's line, or the comment lines right above it."""
    docs: dict[str, str] = {}
    above: list[str] = []
    names = {f.name for f in fields(schema)}
    for line in inspect.getsource(schema).splitlines():
        c = re.match(r"^\s+#\s?(.*)$", line)
        if c:
            above.append(c.group(1).strip())
            continue
        m = re.match(r"^\s+(\w+)\s*:[^=]*=[^#]*(?:#\s?(.*))?$", line)
        if m and m.group(1) in names:
            docs[m.group(1)] = (m.group(2) or " ".join(above)).strip()
        above = []
    return docs


def _value(v) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, tuple):
        return "[" + ",".join(_value(x) for x in v) + "]"
    return str(v)


def _rows(rows: list[tuple[str, str, str]], width: int) -> list[str]:
    """`key  value  text` rows, the text wrapped under itself."""
    k = max(len(r[0]) for r in rows) + 2
    v = max(len(r[1]) for r in rows) + 2
    out = []
    for key, value, text in rows:
        lead = f"  {key:<{k}}{value:<{v}}"
        wrapped = textwrap.wrap(text, max(30, width - len(lead))) or [""]
        out.append(lead + wrapped[0])
        out.extend(" " * len(lead) + w for w in wrapped[1:])
    return out


def help_text(scene: str | None = None, model: str = "wcsph", width: int | None = None) -> str:
    """The help for a scene (None: the keys every scene has) under a model's preset."""
    if width is None:
        width = min(WIDTH, shutil.get_terminal_size((WIDTH, 24)).columns)
    scene = scene if scene in SCENES else None
    model = model if model in MODELS else "wcsph"
    lines = [
        "sphsweep: a 2D SPH fluid simulator (numpy + numba) in a Hydra sweep pipeline. Each case",
        "writes particles.rrd (a Rerun recording) and diagnostics.nc (netCDF); a sweep (-m) gathers",
        "its cases into sweep.nc and figures.",
        "",
        "Usage",
        "  python -m sphsweep +scenario=dam                         one case, into outputs/<date>/<time>/",
        "  python -m sphsweep +scenario=dam viscosity=0.25,2.5 -m   a sweep: comma lists, one case each",
        "  python -m sphsweep +experiment=fig1                      the report's Fig. 1 (3 scenes × 2 μ)",
        "  python -m sphsweep +scenario=NAME --help                 this help with that scene's own keys",
        "  python -m sphsweep +scenario=dam --cfg job               every key with the value it will run",
        "",
        "Scenes (+scenario=NAME)",
    ]
    lines += _rows([(s.name, "validation" if s.validation else "", s.summary)
                    for s in SCENES.values()], width)
    lines += ["", "Models (model=NAME)"]
    lines += _rows([(name, "(default)" if name == "wcsph" else "", MODEL_SUMMARY.get(name, ""))
                    for name in MODELS], width)
    for group, title in (("experiment", "Experiments (+experiment=NAME)"),
                         ("solver", "Solver variants (+solver=NAME; the work-precision sweep's)")):
        lines += ["", title]
        lines += _rows([(p.stem, "", _first_comment(p))
                        for p in sorted((CONF / group).glob("*.yaml"))], width)

    lines += ["", "Keys of a case (key=value; a comma list sweeps it with -m)"]
    run_keys = _yaml_comments(CONF / "config.yaml", stop="hydra")
    lines += _rows([(k, v, c) for k, (v, c) in run_keys.items() if k != "defaults"], width)

    if scene is None:
        # The keys every scene has, described as the dam describes them.
        names = [{f.name for f in fields(s.schema)} for s in SCENES.values()]
        common = [f.name for f in fields(SCENES["dam"].schema) if all(f.name in n for n in names)]
        ref = SCENES["dam"]
        lines += ["", "Scene keys every scene has (scenario.KEY=value; the dam's defaults and units)"]
        note = ["  (lengths in the model's length unit L, times in each scene's own unit;",
                "  +scenario=NAME --help lists that scene's keys, defaults and units)"]
    else:
        ref = SCENES[scene]
        common = [f.name for f in fields(ref.schema)]
        lines += ["", f"Keys of the scene {scene} (scenario.KEY=value; lengths in the model's "
                      "length unit L)"]
        note = []
    docs = field_docs(ref.schema)
    defaults = ref.defaults
    lines += _rows([(k, _value(defaults[k]), docs.get(k, "")) for k in common], width) + note

    units = "SI units" if model == "wcsph" else "the report's units"
    lines += ["", f"Keys of the model (model.KEY=value; the {model} preset's values, in {units}: "
                  f"conf/model/{model}.yaml)"]
    # A key the preset leaves uncommented keeps the meaning wcsph.yaml gives it.
    generic = _yaml_comments(CONF / "model" / "wcsph.yaml")
    rows = []
    for k, (v, c) in _yaml_comments(CONF / "model" / f"{model}.yaml").items():
        meaning = generic.get(k, ("", ""))[1]
        if k in CHOICES:
            names = " | ".join(sorted(CHOICES[k]))
            # A comment that is only a list of the choices gives way to the registry's list.
            desc = next((t for t in (c, meaning) if t and not re.fullmatch(r"\w+(\s*\|\s*\w+)*", t)), "")
            if not (desc and all(name in desc for name in CHOICES[k])):
                desc = f"one of {names}" + (f"; {desc}" if desc else "")
            c = desc
        elif c and meaning and c != meaning:
            c = f"{meaning}; here: {c}"
        else:
            c = c or meaning
        rows.append((k, v, c))
    lines += _rows(rows, width)
    lines += ["", "Hydra's own options (--multirun, --cfg, hydra/launcher=joblib, ...): --hydra-help"]
    return "\n".join(lines) + "\n"


def _template(scene=None, model=None) -> str:
    # Hydra hands the template to string.Template, where `$` starts a placeholder.
    return help_text(scene, model or "wcsph").replace("$", "$$")


OmegaConf.register_new_resolver("sphsweep_help", _template, replace=True)
