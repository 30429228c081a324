"""taylor_green's `jitter` start (scenes/taylor_green.py): the particles moved off the lattice by
at most ± jitter · dx, seeded, with the exact fields at the moved positions."""

import numpy as np

from sphsweep.core.eos import density_np
from sphsweep.core.models import get_model
from sphsweep.scenes import get_scene
from sphsweep.scenes.taylor_green import exact_velocity

SCENE = get_scene("taylor_green")


def build(**kw):
    model = get_model("wcsph")
    p = dict(SCENE.defaults, n_particles=400, **kw)
    return SCENE.build(model, SCENE.default_viscosity(model, **p), **p)


def test_jitter_moves_each_particle_within_its_bound_and_sets_the_exact_fields():
    lattice, moved = build(jitter=0.0), build(jitter=0.2)
    dx, L, U, b = (lattice.info[k] for k in ("dx", "L", "speed", "decay_b"))
    shift = moved.particles.x - lattice.particles.x
    # Uniform in ±0.2 dx on each axis: bounded, and using most of the bound.
    assert np.abs(shift).max() <= 0.2 * dx * (1 + 1e-12)
    assert np.abs(shift).max() > 0.19 * dx and np.abs(shift).mean() > 0.08 * dx
    x = moved.particles.x
    assert x.min() >= 0.0 and x.max() < L
    np.testing.assert_allclose(moved.particles.v, exact_velocity(x, 0.0, U, L, b), rtol=0, atol=1e-15)
    k = 2 * np.pi / L
    p0 = -0.25 * moved.params.rho0 * U * U * (np.cos(2 * k * x[:, 0]) + np.cos(2 * k * x[:, 1]))
    np.testing.assert_allclose(moved.particles.rho, density_np(p0, moved.params), rtol=1e-14)
    # Seeded: the same start again, another with another seed.
    np.testing.assert_array_equal(build(jitter=0.2).particles.x, x)
    assert not np.array_equal(build(jitter=0.2, seed=2).particles.x, x)
