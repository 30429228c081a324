"""The bulk density error and the spray fraction: definitions against hand counts and a brute-force
neighbour count."""

import numpy as np

from sphsweep.core.models import get_model
from sphsweep.core.neighbours import pairs_brute
from sphsweep.core.solver import Solver
from sphsweep.diagnostics import BULK_SHARE, density_error_bulk, lattice_neighbours, pool_height, sample
from sphsweep.scenes import get_scene


def test_lattice_neighbours_counts_by_hand():
    # h = 2.5 dx: 4 at r = 1, 4 at √2, 4 at 2, 8 at √5 (2√2 = 2.83 is out); 3 dx (wcsph's): those
    # and 4 at 2√2 (3 is out); 1.75 dx: r = 1 and √2.
    assert lattice_neighbours(2.5) == 20
    assert lattice_neighbours(3.0) == 24
    assert lattice_neighbours(1.75) == 8
    # A point exactly at h is out (the passes test r < h).
    assert lattice_neighbours(2.0) == 8


def test_bulk_error_and_spray_on_a_crafted_set():
    rho = np.array([1010.0, 990.0, 1000.0, 700.0, 1300.0])
    nnb = np.array([20, 16, 20, 2, 9])
    p99, bulk, spray = density_error_bulk(rho, nnb, 1000.0, 20)
    # Bulk: the first three (16 = 0.8 × 20 counts); the 30 % thinned and the 30 % squeezed
    # particles are out of it, and only the first of them is spray (under 5 neighbours).
    np.testing.assert_allclose(p99, np.percentile([0.01, 0.01, 0.0], 99), rtol=1e-12)
    assert bulk == 3 / 5 and spray == 1 / 5


def test_sampled_bulk_matches_a_brute_force_count():
    """At the start of the dam break (a lattice at rest against wall particles) no particle is spray,
    the bulk is the column less its free-surface fringe, and the bulk fraction is the one a
    brute-force count of neighbours within h gives."""
    case = get_scene("dam").build(get_model("wcsph"), 0.25)
    s = Solver(case.particles, case.domain, case.params, case.emitters)
    out = sample(s, case)
    st = s.state
    ij = pairs_brute(st.x, st.active, case.domain, case.params.h)
    counts = np.bincount(ij[:, 0], minlength=st.n)[st.fluid]
    full = lattice_neighbours(case.params.h / case.params.dx)
    assert full == 24  # wcsph's h = 3 dx
    assert out["spray_fraction"] == 0.0
    assert out["bulk_fraction"] == np.mean(counts >= BULK_SHARE * full)
    assert 0.6 < out["bulk_fraction"] < 0.95
    # The column starts in hydrostatic balance: a Tait fluid at depth d is compressed by
    # ρ/ρ0 − 1 ≈ g d / c0² (to first order in p/(ρ0 c0²)), largest at the floor, g H / c0² = 4.9e-3
    # here (c0 = 10 √(2 g H)); the deepest bulk rows set the 99th percentile, a little above the
    # floor (the bottom row sits dx/2 up).
    top = 9.81 * case.info["column_height"] / case.params.c0**2
    assert 0.8 * top < out["density_error_bulk_p99"] <= 1.01 * top, (out["density_error_bulk_p99"], top)
    assert out["density_error_bulk_p99"] <= out["density_error_max"]


def test_pool_height_is_the_pool_not_the_jet_above_it():
    """A lattice pool 0.2 m deep across a 1 m tank (dx = 0.01), with a continuous jet standing in
    it up to 0.6 m, a jet of drops spaced 3 dx above it, a drop in flight and a sheet climbing the
    right wall: the depth is the pool's, to the particle (the highest particle would say 0.6)."""
    dx, W, H = 0.01, 1.0, 0.2
    gx, gy = np.meshgrid((np.arange(100) + 0.5) * dx, (np.arange(20) + 0.5) * dx)
    pool = np.stack([gx.ravel(), gy.ravel()], 1)
    jet = np.stack([np.full(40, 0.305), H + (np.arange(40) + 0.5) * dx], 1)
    drops = np.stack([np.full(10, 0.705), H + 0.5 * dx + 3 * dx * (np.arange(10) + 1)], 1)
    flight = np.array([[0.5, 0.45]])
    sheet = np.stack([np.full(15, 0.995), H + (np.arange(15) + 0.5) * dx], 1)
    x = np.concatenate([pool, jet, drops, flight, sheet])
    assert x[:, 1].max() > 0.59
    assert abs(pool_height(x, 0.0, 0.0, W, dx) - H) < 1e-12
    # Measured from the floor y0, wherever it is.
    assert abs(pool_height(x + [0.0, 2.0], 0.0, 2.0, W, dx) - H) < 1e-12
    # A pool over 40 % of the floor: most columns are dry, and the median says no pool yet.
    assert pool_height(pool[pool[:, 0] < 0.4], 0.0, 0.0, W, dx) == 0.0
    assert pool_height(np.zeros((0, 2)), 0.0, 0.0, W, dx) == 0.0
