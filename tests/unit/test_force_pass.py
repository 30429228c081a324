"""The force pass against the term twins of test_forces.py for switch tuples that cover every term
and both kernel shapes, with wall particles and periodic axes. A module of its own so that make
test's workers (pytest-xdist, one module each) share its compiles and test_forces.py's evenly."""

import numpy as np
import pytest

from sphsweep.core.kernels import get_kernel
from sphsweep.core.params import KERNEL_SHAPES
from sphsweep.core.terms.shifting import SURFACE
from sphsweep.core.passes import PairSwitches
from tests.unit.test_forces import compiled_pass, flowing, kernel_sums, pair_list, twin

# Every term on and off at least once, both kernel shapes and pressure forms, all viscosities; the
# wcsph and paper presets' own tuples are among them (the second and the paper's). Each tuple costs
# two compiles (dam, periodic channel), 10-20 s each on a cold cache: the default run holds, in the
# dam, the six that between them switch every term on and off, and in the periodic channel the two
# whose terms span the rest (every term at once; wcsph's own); the other combinations of the same
# terms run with `make test-slow`.
SLOW = pytest.mark.slow
SWITCHES = [
    PairSwitches(True, True, 2, True, True, True, True, False, True, False),
    PairSwitches(True, True, 2, True, True, False, False, False, True, True),
    PairSwitches(True, True, 0, False, False, True, True, False, False, True),
    pytest.param(PairSwitches(True, True, 0, True, True, False, False, False, True, False), marks=SLOW),
    pytest.param(PairSwitches(True, False, 2, True, False, True, True, False, True, False), marks=SLOW),
    pytest.param(PairSwitches(True, True, 1, False, True, True, True, False, False, False), marks=SLOW),
    pytest.param(PairSwitches(True, True, 2, True, True, True, False, False, False, False), marks=SLOW),
    PairSwitches(True, False, 1, False, False, False, False, False, False, False),
    # The corrected operators, with and without shifting (its ∇v then corrected too).
    PairSwitches(True, True, 2, True, True, True, True, False, True, True, 1),
    pytest.param(PairSwitches(True, True, 2, False, False, True, False, False, True, False, 1), marks=SLOW),
    # The corrected Laplacian alone, with the continuity rate (its divergence stays standard) and
    # shifting (its ∇v corrected). With `verlet` it is also the force pass of
    # model.operators=divergence_laplacian (whose divergence is the rate pass's, test_forces.py).
    PairSwitches(True, True, 2, True, True, True, True, False, True, True, 2),
    # The continuity's divergence alone in the force pass (a kick-drift integrator's; `verlet` has
    # it in the rate pass, test_forces.py), with shifting (whose ∇v it corrects too), and with the
    # Laplacian (divergence_laplacian): options, not a preset's default, so in the slow run.
    pytest.param(PairSwitches(True, True, 2, True, True, True, True, False, True, True, 3), marks=SLOW),
    pytest.param(PairSwitches(True, True, 2, True, True, True, True, False, True, True, 4), marks=SLOW),
]


def _cases():
    """(sw, scene, mu) for every tuple in both scenes; in the channel only the first two by default."""
    for k, entry in enumerate(SWITCHES):
        sw, marks = (entry.values[0], entry.marks) if hasattr(entry, "values") else (entry, ())
        tag = "".join(str(int(v)) for v in sw[1:])
        yield pytest.param(sw, "dam", 0.25, marks=marks, id=f"{tag}-dam-0.25")
        yield pytest.param(sw, "poiseuille", 300.0, marks=marks if k < 2 else (SLOW,),
                           id=f"{tag}-poiseuille-300.0")


@pytest.mark.parametrize("sw, scene, mu", list(_cases()))
def test_force_pass_matches_the_term_twins(sw, scene, mu):
    """In a tank with wall particles and a flow under way (every term active), and in the periodic
    channel (minimum image, wrapped rows); the pass's `periodic` constant follows the domain."""
    st, domain, prm = flowing(scene, mu)
    sw = sw._replace(periodic=domain.periodic_x or domain.periodic_y)
    if not sw.wendland:
        # Müller's spiky gradient and Laplacian constants with the shape (the state is wcsph's).
        cw, cg, cl = get_kernel("muller2d").coefficients(prm.h)
        prm = prm._replace(cw=cw, cg=cg, cl=cl, kernel_shape=KERNEL_SHAPES["muller"])
    want_a, want_drho, want_n, want_gc, want_gv = twin(st, domain, prm, sw, g=(0.0, -1.0))
    got = compiled_pass(st, domain, prm, sw, g=(0.0, -1.0))
    fl = st.fluid
    assert np.abs(want_a[fl]).max() > 0
    # Sums of ~20 terms in another order: agreement to 1e-10 of the largest contribution.
    np.testing.assert_allclose(got.a[fl], want_a[fl], rtol=0, atol=1e-10 * np.abs(want_a[fl]).max())
    np.testing.assert_array_equal(got.nnb[fl], want_n[fl])
    if sw.continuity:
        np.testing.assert_allclose(got.drho[fl], want_drho[fl], rtol=0,
                                   atol=1e-10 * np.abs(want_drho[fl]).max())
    if sw.shifting:
        want = want_gc[fl]
        moved = (np.abs(want).sum(1) > 0).sum()
        # The dam's free surface is not shifted; the channel has none.
        assert 0 < moved < fl.sum() if scene == "dam" else moved == fl.sum()
        if scene == "dam":
            # Nor is a support's reach below it: particles whose own support is full, unshifted.
            own = kernel_sums(st, *pair_list(st, domain, prm.h), prm, sw.wendland)[fl]
            assert ((own >= SURFACE) & (np.abs(want).sum(1) == 0)).sum() > 10
        np.testing.assert_allclose(got.grad_c[fl], want, rtol=0, atol=1e-10 * np.abs(want).max())
        np.testing.assert_allclose(got.grad_v[fl], want_gv[fl], rtol=0,
                                   atol=1e-10 * np.abs(want_gv[fl]).max())


def test_force_pass_keeps_the_kernel_sum():
    """The force pass keeps each fluid particle's Shepard sum Σ_j V_j W_ij (self included) in
    pa.shepard, which the divergence alone reads for its neighbours (passes.pair_pass): the
    twin's sum over the brute-force pair list, in the dam with its free surface and walls. (A store
    through the tuple, pa.shepard[i] = …, inside numba's prange was dropped without a word: the
    pass stores through a local name.)"""
    st, domain, prm = flowing("dam", 0.25)
    sw = PairSwitches(True, True, 2, True, True, False, False, False, True, True)
    want = kernel_sums(st, *pair_list(st, domain, prm.h), prm)
    st.shepard[:] = np.nan
    got = compiled_pass(st, domain, prm, sw, g=(0.0, -1.0))
    fl = st.fluid
    # A free surface: some supports cut, most full.
    assert (want[fl] < 0.9).sum() > 10 and np.median(want[fl]) > 0.95
    np.testing.assert_allclose(got.shepard[fl], want[fl], rtol=1e-12)
