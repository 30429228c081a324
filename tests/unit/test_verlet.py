"""The `verlet` integrator (wcsph's default): a lone particle bounced off a wall gives no energy
back that it did not bring, where `leapfrog` (ρ kicked beside v) bounces it back faster; its
per-particle density update against numpy."""

import numpy as np
import pytest

from sphsweep.core.eos import pressure_np
from sphsweep.core.rhs import advance_density
from sphsweep.core.models import get_model
from sphsweep.core.solver import Solver
from sphsweep.core.state import FLUID, WALL
from sphsweep.scenes import get_scene


def bounce(integrator, speed, c0_factor=10.0):
    """|v_x| after / before one fluid particle at ρ0, fired at the right wall of the dam tank at
    `speed` (m/s), the rest of the fluid inactive: the spray that ran away in the stability map."""
    model = get_model("wcsph").with_(integrator=integrator, c0_factor=c0_factor)
    case = get_scene("dam").build(model, 0.0, n_particles=500)
    p = case.particles
    f = np.flatnonzero(p.kind == FLUID)
    p.active[f[1:]] = False
    p.x[f[0]] = [case.domain.xmax - 0.05, 0.5 * case.domain.ymax]
    p.v[f[0]] = [speed, 0.0]
    s = Solver(p, case.domain, case.params, case.emitters)
    # Out to the wall and back the same 0.05 m, and on a little: at 2 m/s, 0.065 s.
    res = s.run(0.13 / speed, every=0.13 / speed)
    assert res.status == "completed", res
    i = np.flatnonzero(s.state.active & (s.state.kind == FLUID))[0]
    assert s.state.v[i, 0] < 0, "the particle has not come back from the wall"
    return abs(s.state.v[i, 0]) / speed


@pytest.mark.parametrize("speed, c0_factor", [(2.0, 10.0), (7.5, 10.0), (7.5, 5.0)])
def test_wall_bounce_creates_no_energy(speed, c0_factor):
    # Walls at rest can only take energy: the rebound must not be faster than the approach.
    # Measured 0.9935, 0.9929 and 0.9972 at wcsph's CFL number 0.5 (7.5 m/s is Mach 0.24 and
    # 0.48); with the rest sound speed c0 in the CFL limit instead of the compressed fluid's
    # (timestep.py) the second came back 1.0041 × and the third 0.9997 ×, and at CFL 0.45 the third
    # 1.0082 ×. The artificial viscosity (α = 0.02) takes a little, so not much below 1 either (0.9:
    # a bounce that loses 20 % of its energy would be a damping fault of its own).
    ratio = bounce("verlet", speed, c0_factor)
    assert 0.9 < ratio <= 1.0, ratio


@pytest.mark.slow  # leapfrog's own compile, 23–32 s cold on 2 cores
def test_leapfrog_wall_bounce_gains_energy():
    # The defect `verlet` removes, shown so the test above is known to be able to fail:
    # leapfrog at safety 1 sent the 2 m/s particle back 6 % faster (19 % at 7.5 m/s).
    assert bounce("leapfrog", 2.0) > 1.03


def test_density_update_matches_numpy():
    # ρ += dt dρ/dt and then p = p(ρ) in the same pass, for the active fluid only.
    prm = get_scene("dam").build(get_model("wcsph"), 0.25, n_particles=100).params
    rng = np.random.default_rng(5)
    n = 9000
    kind = np.where(rng.random(n) < 0.3, WALL, FLUID).astype(np.int8)
    active = rng.random(n) < 0.9
    rho = 1000 * (1 + rng.uniform(-0.02, 0.02, n))
    drho = rng.normal(0, 50, n)
    p = rng.normal(0, 1e3, n)
    moved = active & (kind == FLUID)
    want = np.where(moved, rho + 1e-3 * drho, rho)
    want_p = np.where(moved, pressure_np(want, prm), p)
    advance_density(rho, drho, p, kind, active, 1e-3, prm)
    np.testing.assert_array_equal(rho, want)
    # Tait's power in numba and numpy differ in the last bits.
    np.testing.assert_allclose(p, want_p, rtol=1e-12, atol=1e-9)
    assert np.array_equal(p[~moved], want_p[~moved])


def test_verlet_with_summation_density_is_refused_before_any_compute():
    model = get_model("wcsph").with_(density="summation")
    with pytest.raises(ValueError, match=r"integrator: 'verlet' integrates the continuity density"):
        get_scene("dam").build(model, 0.25, n_particles=100)
