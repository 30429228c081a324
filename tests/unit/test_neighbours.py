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


# The tanks' walls are 3 L tall and mostly dry (measured: about 60 % of the dam's wall particles left
# out at 400 particles); the channel's walls are a few rows thick, 17 % of them out of reach; the hydrostatic tank's are
# wet up to the water line.
# The channel's case compiles the periodic variant (45 s of the default run on a cold cache): slow.
@pytest.mark.parametrize("scene, mu, dry", [("dam", 0.25, 0.3),
                                            pytest.param("poiseuille", 300.0, 0.1, marks=pytest.mark.slow),
                                            ("hydrostatic", 0.25, 0.1)])
def test_the_wet_grid_drops_only_walls_no_fluid_reaches(scene, mu, dry):
    """build_wet_grid leaves out exactly the wall particles with no fluid within their stencil (none
    within h of any fluid), and the pair pass and wall pressure give the fluid the same results on
    it: the same candidates in the same order, summed to round-off (a range's padding to whole
    vectors stops at its grid row's end, which moves when walls leave the row: then part of a
    range runs in the scalar remainder loop, and the vectorised sum associates differently)."""
    from sphsweep.core.boundary import wall_pressure
    from sphsweep.core.models import get_model
    from sphsweep.core.neighbours import Grid, build_grid, build_wet_grid
    from sphsweep.core.passes import pair_pass
    from sphsweep.core.solver import Solver
    from sphsweep.core.state import FLUID
    from sphsweep.scenes import get_scene

    case = get_scene(scene).build(get_model("wcsph"), mu, n_particles=400)
    s = Solver(case.particles, case.domain, case.params, case.emitters)
    s.advance_to(float("inf"), max_steps=120)
    prm, spec = case.params, s.grid.spec
    out = []
    for build in ("all", "wet"):
        st = s.state.copy()
        pa = st.arrays()
        g = Grid(spec, st.n)
        if build == "all":
            n_grid = build_grid(pa.x, pa.active, spec, g.cell_start, g.order, g.cell_of)
        else:
            n_grid = build_wet_grid(pa.x, pa.active, pa.kind, spec, g.cell_start, g.order, g.cell_of)
        wall_pressure(pa, spec, g.cell_start, g.order, g.cell_of, n_grid, prm, 0.0, -9.81)
        pair_pass(s.switches.forces)(pa, spec, g.cell_start, g.order, g.cell_of, n_grid, prm,
                                     0.0, -9.81, 0.0)
        out.append((st, set(g.order[:n_grid].tolist())))
    (full, in_full), (wet, in_wet) = out
    fluid = np.flatnonzero(full.fluid)
    walls = np.flatnonzero((full.kind != FLUID) & full.active)
    dropped = np.array(sorted(in_full - in_wet), dtype=np.int64)
    assert set(fluid) <= in_wet and len(dropped) > dry * len(walls), (len(dropped), len(walls))
    assert len(in_wet) > len(fluid)  # some walls are wet
    # Every wall particle within h of a fluid particle is kept.
    reach = pairs_brute(full.x, full.active, case.domain, prm.h)
    near = set(reach[np.isin(reach[:, 0], fluid)][:, 1].tolist())
    assert not near & set(dropped.tolist())
    np.testing.assert_array_equal(wet.nnb[fluid], full.nnb[fluid])
    # Sums of ~20 terms in another association: 1e-13 of the largest (measured 1e-14).
    for name in ("a", "drho"):
        ref = getattr(full, name)[fluid]
        np.testing.assert_allclose(getattr(wet, name)[fluid], ref, rtol=0,
                                   atol=1e-13 * np.abs(ref).max(), err_msg=name)
    kept_walls = np.array(sorted(in_wet - set(fluid.tolist())), dtype=np.int64)
    np.testing.assert_array_equal(wet.p[kept_walls], full.p[kept_walls])
