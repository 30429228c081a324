"""Equations of state: values, inverse, clamp."""

import numpy as np
import pytest

from sphsweep.core.eos import density, pressure, pressure_np, sound_speed_at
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
