"""The per-particle passes of a step (kick, drift, the guard scan) against numpy, on more particles
than one scan chunk, with wall, inactive and (for the scan) non-finite particles mixed in.

These loops run on several threads; a parfor that silently skips a write (numba 0.68 dropped the
ρ update of the kick when it read the arrays from the ParticleArrays tuple) shows up here.
"""

import numpy as np
import pytest

from sphsweep.core.integrators import drift, kick
from sphsweep.core.models import get_model, params
from sphsweep.core.solver import SCAN_CHUNK, scan
from sphsweep.core.state import FLUID, WALL, Domain, Particles

N = 2 * SCAN_CHUNK + 123  # three chunks, the last one partial
DOM = Domain(0.0, 1.0, 0.0, 1.0)


def mixed_state(seed=0):
    rng = np.random.default_rng(seed)
    kind = np.where(rng.random(N) < 0.3, WALL, FLUID).astype(np.int8)
    active = rng.random(N) < 0.9
    return Particles(x=rng.uniform(0.05, 0.95, (N, 2)), v=rng.normal(0, 1, (N, 2)),
                     a=rng.normal(0, 10, (N, 2)), rho=1000 * (1 + rng.uniform(-0.02, 0.02, N)),
                     drho=rng.normal(0, 50, N), mass=np.full(N, 0.1), kind=kind, active=active)


def prm_for(model="wcsph"):
    return params(get_model(model), dx=0.01, mu=0.0, domain=DOM, expected_speed=2.0)


@pytest.mark.parametrize("model", ["wcsph", "paper"])
def test_kick_and_drift_match_numpy(model):
    prm = prm_for(model)
    p = mixed_state()
    before = p.copy()
    moving = p.active & (p.kind == FLUID)
    kick(p.arrays(), 1e-3, prm)
    drift(p.arrays(), 2e-3, prm)
    # Equal to round-off (the compiled loop may fuse multiply and add: one rounding fewer).
    v = before.v + 1e-3 * before.a * moving[:, None]
    np.testing.assert_allclose(p.v, v, rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(p.x, before.x + 2e-3 * v * moving[:, None], rtol=1e-15, atol=1e-15)
    # The continuity form (wcsph) kicks ρ too; summation density (paper) leaves it alone.
    rho = before.rho + (1e-3 * before.drho * moving if model == "wcsph" else 0.0)
    np.testing.assert_allclose(p.rho, rho, rtol=1e-15, atol=0)
    if model == "wcsph":
        assert np.abs(p.rho - before.rho).max() > 0.01  # the kick really moved ρ


def test_scan_matches_numpy_across_chunks():
    prm = prm_for()
    p = mixed_state(1)
    fl = p.active & (p.kind == FLUID)
    # The extremes sit in the last, partial chunk, so a dropped chunk would be seen.
    last = np.flatnonzero(fl)[-1]
    p.v[last] = (3.0, 4.0)
    p.a[last] = (60.0, 80.0)
    p.rho[last] = 1030.0
    vmax, amax, derr, code, n_fluid, comp = scan(p.arrays(), prm, 1e30)
    assert n_fluid == fl.sum()
    assert vmax == pytest.approx(np.linalg.norm(p.v[fl], axis=1).max(), rel=1e-15) and vmax == 5.0
    assert amax == pytest.approx(100.0, rel=1e-15)
    assert derr == pytest.approx((np.abs(p.rho[fl] - 1000.0) / 1000.0).max(), rel=1e-12)
    assert comp == pytest.approx((p.rho[fl] / 1000.0 - 1.0).max(), rel=1e-12) and comp == pytest.approx(0.03)
    assert code == 0
    # A non-finite value in the last chunk only, and a budget the kinetic energy exceeds.
    for field in ("v", "a", "x"):
        q = p.copy()
        getattr(q, field)[last] = (np.nan, 0.0)
        assert scan(q.arrays(), prm, 1e30)[3] == 1, field
    p.v[last] = (0.0, 0.0)
    ke = 0.5 * (p.mass[fl] * (p.v[fl] ** 2).sum(1)).sum()
    assert scan(p.arrays(), prm, ke / prm.guard_energy * 0.999)[3] == 6
    assert scan(p.arrays(), prm, ke / prm.guard_energy * 1.001)[3] == 0
