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
    model.shifting, from the lattice (where these were measured)."""
    model = get_model("wcsph").with_(operators="standard", av_switch="none", shifting=shifting,
                                     delta_hydrostatic=True, delta_gradient=False)
    return vortex(model, n, jitter=0.0)[1]


def vortex(model, n, **scene):
    """(case, kinetic-energy decay-rate error) of taylor_green (Re = 100, 1 L/U) for model at n
    particles (scene: the scene's parameters, its defaults otherwise)."""
    scene_ = get_scene("taylor_green")
    p = dict(n_particles=n, **scene)
    case = scene_.build(model, scene_.default_viscosity(model, **p), **p)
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
    # wcsph's default (model.operators=divergence_laplacian, model.delta_gradient, model.av_switch=
    # viscous) from the scene's start (± 0.1 dx): the vortex decays within 0.17 % of the exact rate
    # at 50 × 50 (measured 2026-12-24; issue 15's target 2 %). The divergence corrected alone with
    # Molteni & Colagrossi's δ-SPH less ρ^H (the default until then) read 1.21 % from that start, the
    # corrected Laplacian with that δ-SPH 0.94 % (its ∇²ρ term dissipates the vortex's energy).
    # 0.5 % holds the measured level and fails both.
    case, err = vortex(get_model("wcsph"), 2500)
    # the artificial term is off: this viscosity is 13 × its ν_AV
    assert case.params.av_alpha == 0.0
    assert err < 0.005, err
