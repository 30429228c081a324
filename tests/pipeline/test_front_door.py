"""What a newcomer meets first: `--help`, refusals that leave nothing behind, and progress output
in proportion to the run."""

import logging

import pytest

from sphsweep.app import run as run_module
from sphsweep.scenes import SCENES
from tests.pipeline.test_sweep import sphsweep


def test_help_lists_scenes_models_and_keys_with_units():
    r = sphsweep("--help")
    assert r.returncode == 0, r.stderr
    out = r.stdout
    for name in SCENES:
        assert f"\n  {name} " in out, name
    for heading in ("Scenes (+scenario=NAME)", "Models (model=NAME)", "Experiments (+experiment=NAME)",
                    "Keys of a case", "Scene keys every scene has", "Keys of the model"):
        assert heading in out, heading
    assert "dynamic viscosity mu: Pa s for wcsph" in out
    assert "rest density (kg m-3)" in out
    # Hydra's own listing would show the internal group that holds the scenes' defaults.
    assert "scene_defaults" not in out and "model_schema" not in out
    assert "== Configuration groups ==" not in out
    assert "Traceback" not in r.stderr


def test_help_for_one_scene_and_model():
    r = sphsweep("+scenario=poiseuille", "model=paper", "--help")
    assert r.returncode == 0, r.stderr
    assert "Keys of the scene poiseuille" in r.stdout
    assert "\n  reynolds      1.0" in r.stdout
    assert "the paper preset's values, in the report's units" in r.stdout
    assert "\n  gas_k               0.005" in r.stdout


# A Hydra refusal (no such option), an internal group, a value refused by validate.
@pytest.mark.parametrize("overrides", [["model=model_schema"], ["+scene_defaults=dam"],
                                       ["scenario.n_particles=3"]])
def test_a_refused_run_leaves_no_folder(overrides, tmp_path):
    # From a fresh working folder, as a newcomer runs it: outputs/<date>/<time>/ is not made.
    r = sphsweep("+scenario=dam", *overrides, cwd=tmp_path)
    assert r.returncode in (1, 2), r.stderr
    assert "Traceback" not in r.stderr
    assert list(tmp_path.iterdir()) == []


def test_a_refused_run_does_not_make_the_folder_it_was_given(tmp_path):
    out = tmp_path / "a" / "b"
    r = sphsweep("+scenario=dam", "viscosity=-1", f"hydra.run.dir={out}")
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [
        "sphsweep: error: viscosity=-1.0 is not allowed; allowed: a dynamic viscosity from 0 to 1e4 (Pa·s)"]
    assert not (tmp_path / "a").exists()


class FakeSolver:
    def __init__(self):
        self.t, self.step_count, self.finished = 0.0, 0, False


def progress_lines(monkeypatch, caplog, wall_s: float, calls: int, **kwargs) -> list[str]:
    """The log lines of a case observed `calls` times, `wall_s` seconds of wall time apart, to
    simulated time 1 s; off a terminal."""
    clock = iter(i * wall_s for i in range(calls + 1))
    monkeypatch.setattr(run_module.time, "perf_counter", lambda: next(clock))
    p = run_module.Progress("dam/default", 1.0, tty=False, **kwargs)
    sv = FakeSolver()
    with caplog.at_level(logging.INFO, logger="sphsweep"):
        for k in range(1, calls + 1):
            sv.t, sv.step_count, sv.finished = k / calls, 100 * k, k == calls
            p(sv)
    p.close()
    return [r.getMessage() for r in caplog.records if r.name == "sphsweep"]


def test_a_short_case_logs_no_progress_lines(monkeypatch, caplog):
    # A Fig. 1 case: 4 s of wall time, 80 outputs. It logged 10 lines before (one per 10 %).
    assert progress_lines(monkeypatch, caplog, wall_s=0.05, calls=80) == []


def test_a_long_case_logs_a_line_every_ten_seconds(monkeypatch, caplog):
    # 60 s of wall time in 60 outputs: a line at 10, 20, ... 50 s (the end is main.py's line).
    lines = progress_lines(monkeypatch, caplog, wall_s=1.0, calls=60)
    assert len(lines) == 5, lines
    assert lines[0] == "dam/default:  16 % (t = 0.1667 of 1 s, 1000 steps; about 50 s left)"
    assert lines[-1].startswith("dam/default:  83 % (t = 0.8333 of 1 s, 5000 steps; about 10 s left)")
