"""The cell grid finds exactly the brute-force neighbour sets."""

import numpy as np
import pytest

from sphsweep.core.neighbours import pairs_brute, pairs_grid
from sphsweep.core.state import Domain

H = 0.1


def as_set(pairs):
    return set(map(tuple, pairs.tolist()))


def layouts():
    rng = np.random.default_rng(7)
    box = Domain(0.0, 1.0, 0.0, 0.6)
    per = Domain(0.0, 1.0, 0.0, 0.6, periodic_x=True, periodic_y=True)
    per_x = Domain(0.0, 0.35, 0.0, 0.6, periodic_x=True)
    g = np.stack(np.meshgrid(np.arange(0.02, 1.0, 0.04), np.arange(0.02, 0.6, 0.04)), -1).reshape(-1, 2)
    edge = np.concatenate([rng.uniform(0, 1, (100, 2)) * [1, 0.02], rng.uniform(0, 1, (100, 2)) * [0.02, 0.6],
                           [[0.0, 0.0], [1.0, 0.6], [1.0, 0.0], [0.0, 0.6]]])
    return {
        "random": (rng.uniform([0, 0], [1, 0.6], (600, 2)), box),
        "lattice": (g, box),
        "clustered": (0.5 + 0.01 * rng.uniform(size=(80, 2)), box),
        "periodic": (rng.uniform([0, 0], [1, 0.6], (600, 2)), per),
        "periodic_lattice": (g, per),
        "periodic_narrow_x": (rng.uniform([0, 0], [0.35, 0.6], (300, 2)), per_x),
        "edge_of_domain": (edge, box),
        "outside_domain": (rng.uniform([-0.3, -0.3], [1.3, 0.9], (400, 2)), box),
        "empty": (np.zeros((0, 2)), box),
        "single": (np.array([[0.5, 0.3]]), box),
    }


@pytest.mark.parametrize("name", sorted(layouts()))
def test_grid_matches_brute_force(name):
    x, domain = layouts()[name]
    active = np.ones(len(x), dtype=bool)
    fast = pairs_grid(x, active, domain, H, margin=0.05)
    slow = pairs_brute(x, active, domain, H)
    assert len(fast) == len(set(map(tuple, fast.tolist()))), "a pair was found twice"
    assert as_set(fast) == as_set(slow)
    if name in ("single", "empty"):
        assert len(fast) == 0


def test_inactive_particles_are_left_out():
    x, domain = layouts()["random"]
    active = np.random.default_rng(3).uniform(size=len(x)) < 0.5
    fast = pairs_grid(x, active, domain, H)
    assert as_set(fast) == as_set(pairs_brute(x, active, domain, H))
    assert active[fast.ravel()].all()


def test_periodic_length_below_three_h_is_refused():
    with pytest.raises(ValueError, match=r"domain.x: a periodic length of 0.25 .* at least 3"):
        pairs_grid(np.zeros((1, 2)), np.ones(1, bool), Domain(0, 0.25, 0, 1, periodic_x=True), H)
