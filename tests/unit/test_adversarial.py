"""Adversarial starts: each either runs or ends with a clear recorded status, never a crash."""

import numpy as np
import pytest

from sphsweep.core.models import get_model
from sphsweep.core.params import STATUS_REASONS
from sphsweep.core.solver import Solver
from sphsweep.scenes import get_scene


def build(model, **kw):
    case = get_scene("dam").build(get_model(model), 0.25, n_particles=200, duration=0.5, **kw)
    return case


def overlap(case):
    f = np.flatnonzero(case.particles.kind == 0)
    case.particles.x[f[1]] = case.particles.x[f[0]]
    case.particles.x[f[3]] = case.particles.x[f[2]]


def into_wall(case):
    # Within half a spacing of the wall line, or on it: the walls push them back in.
    f = np.flatnonzero(case.particles.kind == 0)
    case.particles.x[f[:5], 0] = case.domain.xmin - 0.4 * case.info["dx"]
    case.particles.x[f[5:10], 1] = case.domain.ymin


def outside_walls(case):
    f = np.flatnonzero(case.particles.kind == 0)
    case.particles.x[f[:5], 0] = case.domain.xmin - 0.05 * case.info["L"]


def one_cell(case):
    f = np.flatnonzero(case.particles.kind == 0)
    rng = np.random.default_rng(0)
    case.particles.x[f] = 0.5 * case.info["L"] + 1e-3 * case.info["dx"] * rng.uniform(size=(f.size, 2))


def huge_speed(case):
    f = case.particles.kind == 0
    case.particles.v[f] = [1e3 * case.info["expected_speed"], 0.0]


def non_finite(case):
    f = np.flatnonzero(case.particles.kind == 0)
    case.particles.x[f[0]] = [np.inf, np.nan]


STARTS = {"overlapping": overlap, "on_walls": into_wall, "outside_walls": outside_walls, "all_in_one_cell": one_cell,
          "huge_speeds": huge_speed, "non_finite_position": non_finite}


@pytest.mark.parametrize("model", ["wcsph", "paper"])
@pytest.mark.parametrize("start", sorted(STARTS))
def test_adversarial_start_ends_with_a_status(model, start):
    case = build(model)
    STARTS[start](case)
    s = Solver(case.particles, case.domain, case.params, case.emitters)
    res = s.run(case.end_time, every=case.output_every)
    assert res.status in ("completed", "diverged")
    if res.status == "diverged":
        assert res.reason in STATUS_REASONS.values() and res.reason != "ok"
    if start in ("huge_speeds", "non_finite_position") or (start == "outside_walls" and model == "wcsph"):
        # Caught at once, not after a run of garbage.
        assert res.status == "diverged" and res.steps <= 1
    if start == "on_walls" and model == "wcsph":
        # Adami walls and the contact force push them back in.
        assert res.status == "completed"
        fl = s.state.fluid
        d = case.domain
        assert (s.state.x[fl, 0] >= d.xmin).all() and (s.state.x[fl, 1] >= d.ymin).all()
    # The paper model's clamped walls and summation density turn the same starts into a violent
    # first step; its guards stop them (runaway energy or a leak), which is what is asked.


@pytest.mark.parametrize("model", ["wcsph", "paper"])
def test_column_taller_than_the_walls_of_the_fig1_tank_runs(model):
    # The tank's walls are 3 L high; a column of 2.9 L is the tallest the config allows.
    case = build(model, column_height=2.9)
    s = Solver(case.particles, case.domain, case.params, case.emitters)
    res = s.run(case.end_time, every=case.output_every)
    assert res.status in ("completed", "diverged")
