"""The wcsph model in SI units against numbers from outside the code: water's ρ = 1000 kg/m³ and
g = 9.81 m/s², written here as literals, never read back from the model's preset. A preset whose
g or ρ0 drifted would still agree with itself (every scene scales its times and references by
the preset's own g); these tests do not.

About 1.5 s together on one core once the core is compiled.
"""

import math

import numpy as np
import pytest

from sphsweep.core.models import get_model, params
from sphsweep.core.solver import Solver
from sphsweep.core.state import FLUID, Domain, Particles
from sphsweep.diagnostics import sph_interpolate
from sphsweep.scenes import get_scene

G = 9.81  # m/s², standard gravity to three figures
RHO = 1000.0  # kg/m³, water


def test_a_lone_particle_falls_freely_and_lands_at_sqrt_2H_over_g():
    # One fluid particle, wcsph, released at rest H = 1 m above the floor of an empty box (no wall
    # particles): no neighbour within h, so pressure, viscosity, δ-SPH and the wall terms are all
    # zero and it falls under gravity alone: y = H − ½ g t², landing at t = √(2H/g) = 0.4515 s at
    # −√(2gH) = −4.429 m/s. Störmer–Verlet integrates a constant acceleration exactly, so the only
    # error is round-off over the ~1,100 steps (measured 4e-16 m, 1e-14 m/s): 1e-9 m and 1e-8 m/s
    # are far above that and far below the 8 cm (and 0.2 m/s) a g of 9.0 would make at landing.
    # The box's floor is 1 mm below y = 0: a particle that lands on the wall line itself is caught
    # by the backstop when round-off puts it 1e-16 m below it (boundary.wall_backstop).
    H = 1.0
    model = get_model("wcsph")
    domain = Domain(0.0, 1.0, -1e-3, 2.0)
    dx = 0.02
    prm = params(model, dx=dx, mu=0.0, domain=domain, expected_speed=math.sqrt(2 * G * H))
    one = Particles(x=np.array([[0.5, H]]), v=np.zeros((1, 2)), rho=np.array([RHO]),
                    mass=np.array([RHO * dx * dx]), kind=np.array([FLUID]), active=np.array([True]))
    s = Solver(one, domain, prm)
    t_land = math.sqrt(2 * H / G)
    rec = []
    res = s.run(t_land, [lambda sv: rec.append((sv.t, *sv.state.x[0], *sv.state.v[0]))],
                every=t_land / 20)
    assert res.status == "completed", res.reason
    t, x, y, vx, vy = np.array(rec).T
    assert t.size == 21 and t[-1] == t_land
    np.testing.assert_allclose(y, H - 0.5 * G * t**2, rtol=0, atol=1e-9)
    np.testing.assert_allclose(vy, -G * t, rtol=0, atol=1e-8)
    assert np.all(x == 0.5) and np.all(vx == 0.0)  # nothing pushes it sideways
    # At y = 0 at t_land, not before: it was above it at the previous output (y = 0.1 m).
    assert abs(y[-1]) < 1e-9 and y[-2] > 0.05
    assert vy[-1] == pytest.approx(-math.sqrt(2 * G * H), abs=1e-8)
    assert res.wall_catches == 0  # it reached the floor line, it did not cross it


def test_settled_column_pressure_is_rho_g_depth():
    # The hydrostatic scene with wcsph at 20 × 20 particles: water 0.5 m deep in a 0.5 m tank
    # (dx = 0.025 m), gravity eased in over 1 √(L/g), then left to settle to 4 √(L/g) (1.28 s).
    # The pressure a gauge reads (averaged over the last quarter, the column at rest; the
    # weakly compressible column rings acoustically around it) at nine probes on the centre line,
    # 0.05–0.45 m deep, against 1000 × 9.81 × depth in Pa.
    # Tolerance 2.5 % of ρ g H = 123 Pa at every probe: measured at most 1.2 % (at the deepest
    # probe, 2 dx above the floor, where the kernel reaches into the wall particles; 0.1 % at the
    # shallowest), the resolution ladder's level at 20 × 20 (docs/accuracy.md: 1.14 %). A g of
    # 9.0 would put the deepest probe 7.4 % of ρ g H further off.
    case = get_scene("hydrostatic").build(get_model("wcsph"), 0.25, n_particles=400, depth=0.5,
                                          tank_width=0.5, ramp=1.0, duration=4.0)
    x0 = case.particles.x[case.particles.kind == FLUID]
    dx = 0.025
    # The geometry the reference assumes: a 20 × 20 lattice filling 0.5 m × 0.5 m.
    assert x0.shape[0] == 400
    assert x0[:, 1].max() + 0.5 * dx == pytest.approx(0.5, abs=1e-12)
    assert x0[:, 0].max() + 0.5 * dx == pytest.approx(0.5, abs=1e-12)
    depth = np.linspace(0.05, 0.45, 9)
    probes = np.stack([np.full(depth.size, 0.25), 0.5 - depth], 1)
    s = Solver(case.particles, case.domain, case.params, case.emitters)
    t, p, vmax = [], [], []

    def watch(sv):
        st = sv.state
        t.append(sv.t)
        p.append(sph_interpolate(st, probes, st.p, case.params.h))
        vmax.append(np.hypot(*st.v[st.fluid].T).max())

    res = s.run(case.end_time, [watch], every=case.end_time / 80)
    assert res.status == "completed", res.reason
    late = np.arange(len(t)) >= 0.75 * (len(t) - 1)
    # Settled: in the last quarter the fastest particle's dynamic pressure ½ ρ v² stays under
    # 2.5 Pa, 2 % of the tolerance (measured 1.35 Pa, v = 5 cm/s as the last ringing decays), so
    # what is left of the motion cannot move a reading.
    assert 0.5 * RHO * max(np.asarray(vmax)[late]) ** 2 < 2.5
    gauge = np.asarray(p)[late].mean(0)
    np.testing.assert_allclose(gauge, RHO * G * depth, rtol=0, atol=0.025 * RHO * G * 0.5)
