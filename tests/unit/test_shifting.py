"""Particle shifting (terms/shifting.py) against the Taylor–Green vortex's exact decay, and the
free surface left alone."""

import numpy as np
import pytest

from sphsweep.core.models import get_model
from sphsweep.core.solver import Solver
from sphsweep.diagnostics import sample
from sphsweep.scenes import get_scene


def taylor_green(shifting, n=2500):
    """The kinetic-energy decay-rate error of taylor_green (Re = 100, 1 L/U) at n particles, for
    wcsph with the standard divergence and artificial viscosity (+solver=wcsph_standard) and
    model.shifting."""
    return vortex(get_model("wcsph").with_(operators="standard", av_switch="none", shifting=shifting), n)[1]


def vortex(model, n):
    """(case, kinetic-energy decay-rate error) of taylor_green (Re = 100, 1 L/U) for model at n
    particles."""
    scene = get_scene("taylor_green")
    case = scene.build(model, scene.default_viscosity(model, n_particles=n), n_particles=n)
    s = Solver(case.particles, case.domain, case.params, case.emitters)
    times, records = [], []

    def observe(solver):
        times.append(solver.t)
        records.append(sample(solver, case))

    assert s.run(case.end_time, [observe], case.output_every).status == "completed"
    return case, case.summarize(np.array(times), records, case)["ke_decay_rate_error"]


@pytest.mark.slow  # the standard divergence's compiles, with and without shifting (an option's)
def test_shifting_brings_the_vortex_decay_closer_to_the_exact_one():
    # With the standard divergence (wcsph's default until 2026-12-22): without shifting the
    # Lagrangian lattice comes apart at the stagnation points and the vortex
    # decays several times too fast; δ+-SPH's coefficient (A = 2) more than halves that error at
    # the scene's 50 × 50 (measured 2.83 -> 1.28; 100 × 100: 1.82 -> 0.75; 30 × 30 only 3.60 ->
    # 2.95). Both are still far from the 2 % issue 15 asks: shifting alone is not the cure.
    off, on = taylor_green(0.0), taylor_green(2.0)
    assert on < 0.6 * off, (off, on)


def test_the_default_meets_the_vortex_decay_target():
    # wcsph's default (model.operators=divergence, model.av_switch=viscous): with the continuity's
    # divergence corrected the box's mean pressure no longer rises on the strained arrangement, and
    # without the artificial term's 7.5 % of extra viscosity the vortex decays within 0.86 % of the
    # exact rate at 50 × 50 (measured; the standard divergence with the whole term 0.85, issue 15's
    # target 2 %). 1.2 % holds the measured level; the divergence alone (α whole) gives 4.5 %, the
    # standard divergence with the share 79 %.
    case, err = vortex(get_model("wcsph"), 2500)
    # the artificial term is off: this viscosity is 13 × its ν_AV
    assert case.params.av_alpha == 0.0
    assert err < 0.012, err
