"""Equations of state: values, inverse, clamp, the column at rest."""

import numpy as np
import pytest

from sphsweep.core.eos import column_pressure_np, density, density_np, pressure, pressure_np, sound_speed_at
from sphsweep.core.models import get_model, params
from sphsweep.core.state import Domain

DOM = Domain(0, 1, 0, 1)


def prm(model, **kw):
    return params(get_model(model).with_(**kw), dx=0.01, mu=0.0, domain=DOM, expected_speed=2.0)


def test_tait_values_and_sound_speed():
    p = prm("wcsph", clamp_pressure=False)
    assert p.c0 == pytest.approx(20.0)
    assert pressure(1000.0, p) == 0.0
    # dp/dρ at ρ0 is c0².
    eps = 1e-3
    assert (pressure(1000.0 + eps, p) - pressure(1000.0 - eps, p)) / (2 * eps) == pytest.approx(400.0, rel=1e-6)
    assert pressure(1010.0, p) == pytest.approx(400.0 * 1000 / 7 * (1.01**7 - 1))


@pytest.mark.parametrize("model", ["wcsph", "paper"])
def test_sound_speed_at_a_compression_is_the_eos_slope(model):
    # c² = dp/dρ at ρ0 (1 + compression), by central differences of p itself; tension (a negative
    # compression) keeps the rest sound speed, the bound the CFL limit needs.
    p = prm(model, clamp_pressure=False)
    for comp in (0.0, 0.01, 0.1, 0.3):
        rho = p.rho0 * (1.0 + comp)
        eps = 1e-6 * p.rho0
        slope = (pressure(rho + eps, p) - pressure(rho - eps, p)) / (2 * eps)
        assert sound_speed_at(comp, p) ** 2 == pytest.approx(slope, rel=1e-6), comp
    assert sound_speed_at(-0.4, p) == sound_speed_at(0.0, p)
    if model == "wcsph":
        # Tait, γ = 7: (1.3)³ = 2.197 × c0 in fluid compressed by 30 %.
        assert sound_speed_at(0.3, p) == pytest.approx(2.197 * p.c0, rel=1e-12)


def test_ideal_gas_is_linear():
    p = prm("paper")
    assert pressure(1.5, p) == pytest.approx(0.005 * 0.5)
    assert pressure(0.5, p) == pytest.approx(-0.005 * 0.5)  # the report does not clamp


@pytest.mark.parametrize("model", ["wcsph", "paper"])
def test_inverse_round_trips(model):
    p = prm(model, clamp_pressure=False)
    for rho in p.rho0 * np.array([0.9, 0.99, 1.0, 1.01, 1.2]):
        assert density(pressure(rho, p), p) == pytest.approx(rho, rel=1e-10)


def test_clamp_removes_tension():
    p = prm("wcsph", clamp_pressure=True)
    assert pressure(990.0, p) == 0.0
    np.testing.assert_array_equal(pressure_np([990.0, 1000.0], p), [0.0, 0.0])
    assert pressure_np([1010.0], p)[0] == pytest.approx(pressure(1010.0, p))


@pytest.mark.parametrize("model, c0_factor", [("wcsph", 10.0), ("wcsph", 3.0), ("paper", None)])
def test_column_at_rest_is_the_integrated_eos(model, c0_factor):
    # The closed forms against their brute-force twin: dp/dy = −ρ(p) g by RK4 in 4,000 steps
    # (error ~1e-13 of ρ0 g H); and the column they give holds the mass that set its floor's
    # pressure (trapezoid over 4,000 intervals: ~1e-7). c0_factor 3 compresses Tait's fluid by
    # ~5 % at the floor, the ideal gas (paper, k = 0.005) by several-fold: both regimes.
    kw = dict(clamp_pressure=False) | (dict(c0_factor=c0_factor) if c0_factor else {})
    p = prm(model, **kw)
    g, H = 9.81 if model == "wcsph" else 0.00981, 0.5
    p_floor = p.rho0 * g * H
    y = np.linspace(0.0, H, 4001)
    exact = column_pressure_np(y, p_floor, g, p)
    ode = np.empty_like(y)
    ode[0] = p_floor
    dy = y[1] - y[0]
    f = lambda q: -g * density_np(q, p)  # noqa: E731
    for i in range(y.size - 1):
        k1 = f(ode[i])
        k2 = f(ode[i] + 0.5 * dy * k1)
        k3 = f(ode[i] + 0.5 * dy * k2)
        k4 = f(ode[i] + dy * k3)
        ode[i + 1] = ode[i] + dy / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert np.abs(exact - np.maximum(ode, 0.0)).max() < 1e-10 * p_floor
    # The surface: where p reaches 0, below H (the fluid is compressed), and 0 above it; the mass
    # under it, ρ0 H.
    wet = exact > 0
    assert not wet.all() and (exact[~wet] == 0).all() and (np.diff(wet.astype(int)) <= 0).all()
    lo, hi = 0.0, H  # the surface by bisection on p > 0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if column_pressure_np(mid, p_floor, g, p) > 0 else (lo, mid)
    top = lo
    assert top < H
    ys = np.linspace(0.0, top, 4001)
    mass = np.trapezoid(density_np(column_pressure_np(ys, p_floor, g, p), p), ys)
    assert mass == pytest.approx(p.rho0 * H, rel=1e-6)
    # And it is not the incompressible column: lower everywhere above the floor, below H.
    assert (exact[1:-1] < p_floor * (1 - y[1:-1] / H)).all()
