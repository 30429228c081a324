"""The front door: README's commands are Makefile targets, every link of README and docs/ resolves
to a file of the repository, and the help text describes every key it lists."""

import re
from dataclasses import fields
from pathlib import Path

import pytest

from sphsweep.app.help import field_docs, help_text
from sphsweep.core.models import MODELS
from sphsweep.scenes import SCENES

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
# [text](target) and ![alt](target); a target ends at the first space or closing parenthesis.
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)[^)]*\)")


def make_targets() -> set[str]:
    return set(re.findall(r"^([\w-]+):", (ROOT / "Makefile").read_text(), flags=re.M))


def test_readme_first_screen_has_the_two_commands_and_the_picture():
    text = (ROOT / "README.md").read_text()
    first = text[:text.index("## One case")]
    for command in ("make fig1", "make test"):
        assert f"    {command}" in first, command
    assert "](docs/images/fig1.png)" in first
    assert (ROOT / "docs/images/fig1.png").stat().st_size > 10_000
    assert {"fig1", "test"} <= make_targets()


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_make_command_is_a_target(page):
    # `make X` in code spans, and commands in indented code blocks (`time make X` too).
    text = page.read_text()
    named = set(re.findall(r"`(?:time )?make ([a-z][\w-]*)", text))
    named |= set(re.findall(r"^ {4,}(?:time )?make ([a-z][\w-]*)", text, flags=re.M))
    assert page.name != "README.md" or {"fig1", "test", "accuracy", "stress", "bench"} <= named
    assert named - make_targets() == set(), f"{page.name} names make targets the Makefile lacks"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_link_resolves(page):
    text = page.read_text()
    links = LINK.findall(text)
    missing = []
    for target in links:
        if re.match(r"[a-z]+:", target) or target.startswith("#"):
            continue  # a URL or an anchor of the same page
        path = (page.parent / target.split("#")[0]).resolve()
        if not path.exists() or ROOT not in path.parents:
            missing.append(target)
    assert not missing, f"{page.name}: links to nothing in the repository: {missing}"


def test_the_readme_links_to_every_docs_page():
    text = (ROOT / "README.md").read_text()
    for page in (ROOT / "docs").glob("*.md"):
        assert f"](docs/{page.name})" in text, page.name


def test_no_page_cites_the_files_that_never_shipped():
    # docs/design.md and docs/references.md are those files, and say so once; nothing else may
    # send a reader to them.
    sources = [ROOT / "README.md", *(p for p in PAGES if p.name not in ("design.md", "references.md")),
               *ROOT.glob("sphsweep/**/*.py"), *ROOT.glob("conf/**/*.yaml"), *ROOT.glob("notebooks/*.ipynb"),
               *(p for p in ROOT.glob("tests/**/*.py") if p != Path(__file__))]
    for path in sources:
        for name in ("REFERENCES.md", "DESIGN.md"):
            assert name not in path.read_text(), f"{path.relative_to(ROOT)} cites {name}"


@pytest.mark.parametrize("name", sorted(SCENES))
def test_every_scene_key_has_its_description(name):
    docs = field_docs(SCENES[name].schema)
    assert set(docs) == {f.name for f in fields(SCENES[name].schema)}
    assert all(docs.values()), {k: v for k, v in docs.items() if not v}


def _rows(text: str, title: str) -> dict[str, str]:
    """{key: the rest of its row} of the help section whose title starts with `title`."""
    section = text.split("\n" + title, 1)[1].split("\n\n", 1)[0]
    rows = {}
    for line in section.splitlines()[1:]:
        m = re.match(r"^  (\w+)\s+(.*)$", line)
        if m:
            rows[m.group(1)] = m.group(2)
    return rows


@pytest.mark.parametrize("model", sorted(MODELS))
def test_help_describes_every_model_key(model):
    text = help_text(None, model, width=100)
    rows = _rows(text, "Keys of the model")
    values = [line.split(":")[0].strip() for line in (ROOT / "conf/model" / f"{model}.yaml").read_text().splitlines()
              if re.match(r"^\w+:", line)]
    assert list(rows) == values
    # A row is its key, its value and a description: no key is left bare.
    assert all(len(r.split()) >= 2 for r in rows.values()), [k for k, r in rows.items() if len(r.split()) < 2]
    assert "one of muller2d | report3d | wendland2d" in rows["kernel"]


def test_help_lists_scenes_models_and_keys_with_units():
    text = help_text(None, "wcsph", width=100)
    for name, scene in SCENES.items():
        assert re.search(rf"^  {name}\s.*{re.escape(scene.summary)}", text, flags=re.M), name
    assert re.search(r"^  wcsph\s+\(default\)", text, flags=re.M)
    assert re.search(r"^  paper\s", text, flags=re.M)
    case = _rows(text, "Keys of a case")
    assert "Pa s" in case["viscosity"]
    scene = _rows(text, "Scene keys every scene has")
    assert set(scene) == {"n_particles", "spacing", "duration", "output_every"}
    assert "√(L/g)" in scene["duration"]
    model = _rows(text, "Keys of the model")
    assert "(kg m-3)" in model["rho0"] and "(s)" in model["dt"]
    assert "scene_defaults" not in text and "model_schema" not in text


def test_help_for_a_scene_lists_its_own_keys_and_defaults():
    text = help_text("multi_stream", "wcsph", width=100)
    rows = _rows(text, "Keys of the scene multi_stream")
    assert list(rows) == [f.name for f in fields(SCENES["multi_stream"].schema)]
    assert rows["nozzle_x"].startswith("[0.2,0.5,0.8]") and "/ L" in rows["nozzle_x"]
    assert rows["start"].split()[0] == "[0.0,1.5,3.0]" and "√(L/g)" in rows["start"]
