"""The operators and the whole scheme against manufactured solutions (analysis/verification.py,
scenes/mms.py, core/terms/forcing.py): observed orders between two coarse resolutions."""

import math

import numpy as np
import pytest

from sphsweep.analysis.verification import operator_error
from sphsweep.core.models import get_model
from sphsweep.core.solver import Solver
from sphsweep.core.terms import forcing
from sphsweep.scenes import get_scene

CORRECTED = get_model("wcsph").with_(operators="corrected")
# conf/solver/wcsph_corrected.yaml, the confined-flow solver.
CONFINED = CORRECTED.with_(shifting=8.0, av_alpha=0.0, delta=0.0, cfl=0.25)  # conf/solver/wcsph_corrected.yaml


def order(e1, e2):
    """Observed order between spacings dx and dx/2."""
    return math.log(e1 / e2) / math.log(2.0)


@pytest.mark.parametrize("code", [1, 2])
def test_the_compiled_source_is_its_finite_difference_twin(code):
    """S = (u·∇)u + ∇p/ρ − ν∇²u in closed form against central differences of the exact fields
    (steps 1e-4 L and 1e-3 L: truncation about 1e-7 of S), for the cells and the channel."""
    x = np.random.default_rng(code).uniform(0.02, 0.98, (100, 2))
    U, P, L, nu, rho = 0.31, 98.0, 1.0, 0.0063, 1003.0
    want = forcing.source_np(x, code, U, P, L, nu, np.full(len(x), rho))
    got = np.array([forcing.source.py_func(a, b, code, U, P, L, nu, rho) for a, b in x])
    np.testing.assert_allclose(got, want, rtol=0, atol=2e-6 * np.abs(want).max())


def test_the_channel_solution_meets_its_walls():
    """No slip and ∂p/∂y = 0 at y = 0 and L: what the wall particles' extrapolation assumes."""
    x = np.stack([np.linspace(0, 1, 7), np.zeros(7)], 1)
    for y in (0.0, 1.0):
        x[:, 1] = y
        vel, _ = forcing.exact_np(x, 2, 0.3, 90.0, 1.0)
        assert np.abs(vel).max() < 1e-12
        _, p_in = forcing.exact_np(x + [0, 1e-4 if y == 0 else -1e-4], 2, 0.3, 90.0, 1.0)
        assert np.abs(p_in).max() < 1e-5 * 90.0  # p ∝ sin²(πy): flat at the wall


@pytest.mark.parametrize("op", ["gradient", "laplacian", "divergence"])
def test_corrected_operators_are_second_order_on_a_lattice(op):
    """On a lattice the corrected gradient, Laplacian and divergence converge at order 2 (measured
    1.98, 1.99, 1.99 between 20² and 40² at wcsph's h = 3 dx); the standard ones stall at the
    lattice factor, which at h = 2.5 dx is large enough to show by 40² (its gradient and Laplacian
    stall at 0.034 and 0.045 there, at 0.0036 and 0.016 at 3 dx, by 160²: make accuracy's table)."""
    e1, e2 = (operator_error(op, n, CORRECTED) for n in (20, 40))
    assert order(e1, e2) >= 1.8
    narrow = get_model("wcsph").with_(h_over_dx=2.5)
    c2, s2 = (operator_error(op, 40, m) for m in (narrow.with_(operators="corrected"), narrow))
    assert c2 < 0.3 * s2


@pytest.mark.parametrize("op", ["gradient", "divergence"])
def test_corrected_gradient_and_divergence_converge_on_a_jittered_lattice(op):
    """Particles moved by ±0.1 dx: order ≥ 1.5 (measured 1.86 and 1.82 between 20² and 40²), where
    the standard gradient's error grows as 1/dx (its zeroth-order term p_i Σ V_j ∇W_ij)."""
    e1, e2 = (operator_error(op, n, CORRECTED, jitter=0.1, seed=k) for k, n in enumerate((20, 40)))
    assert order(e1, e2) >= 1.5


def mms_error(n, model, walls=False):
    scene = get_scene("mms")
    case = scene.build(model, scene.default_viscosity(model), n_particles=n, walls=walls)
    s = Solver(case.particles, case.domain, case.params, case.emitters)
    s.advance_to(case.end_time)
    from sphsweep.scenes.mms import errors

    return errors(s.state, case.info)[0]


def test_the_periodic_scheme_converges_at_order_one_and_a_half():
    """The whole scheme on the manufactured cells (Re = 50, to t = L/U), 20² and 40² particles, with
    the confined-flow solver at its CFL number 0.25: velocity L1 error 1.33 % and 0.42 %, order
    1.67 (measured; 0.155 % at 80²). At wcsph's 0.5 it was 5.0 % and 3.0 %, order 0.75: the
    scheme has no damping, and its step is the preset's. The test holds the order at 1.5."""
    e1, e2 = mms_error(400, CONFINED), mms_error(1600, CONFINED)
    assert e2 < 0.01
    assert order(e1, e2) >= 1.5
