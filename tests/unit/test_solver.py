"""Whole runs: a column at rest stays at rest, dam breaks do not leak, mass is kept, guards fire."""

import math

import numpy as np
import pytest

from sphsweep.core.models import get_model, params
from sphsweep.core.solver import Solver
from sphsweep.core.state import FLUID, Domain, Particles
from sphsweep.scenes import get_scene


def make(scene, model, mu=0.25, **kw):
    case = get_scene(scene).build(get_model(model) if isinstance(model, str) else model, mu, **kw)
    return case, Solver(case.particles, case.domain, case.params, case.emitters)


def test_column_at_rest_stays_at_rest():
    # A 16 × 31 column filling its tank: hydrostatic start, wcsph walls, for 12 √(L/g) (3.8 s).
    case, s = make("dam", "wcsph", n_particles=500, tank_width=0.25, duration=12.0)
    H = case.info["column_height"]
    m0 = case.particles.mass[case.particles.kind == FLUID].sum()
    speeds, bulk = [], []

    def watch(sv):
        sp = np.hypot(*sv.state.v[sv.state.fluid].T)
        speeds.append(sp.max())
        bulk.append(np.percentile(sp, 90))

    res = s.run(case.end_time, [watch], every=case.output_every)
    st = s.state
    fl = st.fluid
    assert res.status == "completed"
    # The settling noise of a weakly compressible column: start-up waves of at most the order of
    # the hydrostatic compression's acoustic scale g H / c0 = u / 20 (c0 = 10 u, u = √(2gH) ≈
    # 3.1 m/s), which then die out. Measured (wcsph's defaults, h = 3 dx): every particle at most
    # 0.54 % of u; the 90th percentile of the speed peaks at 0.0126 m/s (0.40 % of u, t ≈ 1 s) and
    # is 0.0007 m/s over the last eighth of the run (0.06 × its peak). At h = 2.5 dx (wcsph's
    # default until the change to 3) the column was 5–10 × noisier: every particle up to 0.10 m/s,
    # the 90th percentile 0.059 m/s falling to 0.016 (0.27 ×), a particle of the row next to the
    # floor popping now and then. Bounds: 4 % of u (under the acoustic scale), and the last
    # eighth's 90th percentile under 0.15 × its peak and 0.1 % of u, which noise that does not
    # decay fails.
    u = math.sqrt(2 * 9.81 * H)
    assert max(speeds) < 0.04 * u
    last = 7 * len(bulk) // 8
    assert max(bulk[last:]) <= 0.15 * max(bulk)
    assert max(bulk[last:]) < 0.001 * u
    assert np.all((st.x[fl, 0] > 0) & (st.x[fl, 0] < 0.25) & (st.x[fl, 1] > 0))
    # Density within 1 % of ρ0 (the hydrostatic head gives 0.5 % at the bottom).
    assert np.abs(st.rho[fl] / 1000.0 - 1).max() < 0.01
    assert st.mass[st.kind == FLUID].sum() == m0


@pytest.mark.parametrize("model", ["wcsph", "paper"])
def test_dam_break_no_leak(model):
    # No fluid particle is ever outside the tank's walls (x = 0, x = W, y = 0, up to the walls' top
    # at 3 L), checked at 4 × the scene's output cadence (every 0.0125 √(L/g), 160 times over the
    # run). wcsph: the wall particles must hold every particle at least 0.1 dx off each wall line
    # (fluid at rest sits 0.5 dx in front of it; the surge's impact on the right wall brings it to
    # 0.24 dx, measured), so a wall that lets fluid reach its line fails even though the backstop
    # (which acts at the line, and counts) would put it back. paper: clamp-and-damp walls put a
    # crossing particle on the line itself, so there the bound is the line.
    case, s = make("dam", model, n_particles=300, duration=2.0)
    dx, W, top = case.info["dx"], case.info["tank_width"], case.info["wall_height"]
    margin = 0.1 * dx if model == "wcsph" else 0.0
    gaps = []

    def watch(solver):
        x = solver.state.x[solver.state.fluid]
        gaps.append((x[:, 0].min(), W - x[:, 0].max(), x[:, 1].min(), top - x[:, 1].max()))

    res = s.run(case.end_time, [watch], every=case.output_every / 4)
    assert res.status == "completed", res.reason
    gaps = np.array(gaps)
    assert len(gaps) > 100
    closest = gaps.min(0) / dx
    assert np.all(gaps >= margin), f"closest approach to (left, right, floor, top) in dx: {closest}"
    # The wall particles hold the fluid by themselves: their backstop never had to act.
    assert res.wall_catches == 0
    # The fluid has moved: the front is past the column (paper's viscous gas spreads slowest).
    fl = s.state.fluid
    assert s.state.x[fl, 0].max() > 1.04 * case.info["column_width"]


@pytest.mark.parametrize("model", ["wcsph", "paper"])
def test_emitted_particles_leave_the_nozzle_at_its_speed(model):
    case, s = make("single_stream", model, n_particles=200, duration=0.3)
    speed = case.info["stream_speed"]
    s.run(case.end_time, every=case.output_every)
    assert s.status == "completed", s.reason
    fl = s.state.fluid
    v = np.hypot(*s.state.v[fl].T)
    # Free fall from the nozzle for 0.3 √(L/g) adds at most 0.3 √(gL): no particle may be faster.
    assert v.max() < speed + 0.31 * math.sqrt(case.info["g"] * case.info["L"])


def test_emitted_mass_is_whole_particles():
    case, s = make("single_stream", "wcsph", n_particles=200, duration=1.0)
    m = case.info["mass"]
    s.run(case.end_time, every=case.output_every)
    n = int(s.state.fluid.sum())
    assert 0 < n <= 200
    assert s.state.mass[s.state.fluid].sum() == pytest.approx(n * m, rel=1e-15)


def test_reordering_changes_no_result():
    model = get_model("wcsph")
    outs = []
    for every in (0, 7):
        case, s = make("dam", model.with_(reorder_every=every), n_particles=200, duration=0.3)
        s.run(case.end_time, every=case.output_every)
        outs.append(s.state.by_pid())
    # Same sums in another order: agreement to round-off growth over ~1000 steps.
    np.testing.assert_allclose(outs[0].x, outs[1].x, atol=1e-9)


def test_guard_non_finite():
    case, s = make("dam", "wcsph", n_particles=200, duration=1.0)
    s.state.v[np.flatnonzero(s.state.fluid)[5], 0] = np.nan
    res = s.run(case.end_time, every=case.output_every)
    assert res.status == "diverged" and "non-finite" in res.reason
    assert res.steps <= 2


def test_guard_runaway_with_a_fixed_step_far_too_large():
    model = get_model("wcsph").with_(timestep="fixed", dt=2e-3)
    case, s = make("dam", model, n_particles=500, duration=2.0)
    res = s.run(case.end_time, every=case.output_every)
    assert res.status == "diverged"
    assert res.steps < 200, res  # stopped within a few dozen steps of the blow-up, not at the end


def test_guard_energy_catches_a_slow_viscous_blow_up():
    # Müller viscosity past its explicit limit: speeds stay far under the speed guard (10 × V_max)
    # while kinetic energy grows ×500; at visc_number 0.1 the same case is stable.
    outcomes = {}
    for vn in (0.1, 0.15):
        case, s = make("dam", get_model("paper").with_(visc_number=vn), mu=2.5, n_particles=500,
                       duration=1.0)
        outcomes[vn] = s.run(case.end_time, every=case.output_every)
    assert outcomes[0.1].status == "completed"
    assert outcomes[0.15].status == "diverged" and "kinetic energy" in outcomes[0.15].reason
    assert outcomes[0.15].steps < 500


def test_guard_leak():
    case, s = make("dam", "wcsph", n_particles=200, duration=1.0)
    i = np.flatnonzero(s.state.fluid)[0]
    # Over the open top: the walled sides have the backstop (the next test), the top only the guard.
    s.state.x[i] = [0.5, case.domain.ymax + 0.5]
    res = s.run(case.end_time, every=case.output_every)
    assert res.status == "diverged" and "left the domain" in res.reason
    assert res.steps <= 1


def test_wall_backstop_catches_what_the_wall_particles_let_through():
    # A particle fired at the floor at 0.8 c0 from just above it: the contact force stops only
    # particles slower than about 0.26 c0 (its work over dx is 0.1 c0²/3), so this one reaches the
    # wall line, where the backstop puts it back; nothing leaves, and the run carries on.
    case, s = make("dam", "wcsph", n_particles=200, duration=0.5)
    fl = np.flatnonzero(s.state.fluid)
    i = fl[np.argmin(s.state.x[fl, 1])]
    s.state.v[i] = (0.0, -0.8 * case.params.c0)
    d = case.domain
    lowest = []
    res = s.run(case.end_time, [lambda sv: lowest.append(sv.state.x[sv.state.fluid, 1].min())],
                every=case.output_every / 8)
    assert res.wall_catches >= 1
    assert res.status == "completed", res.reason
    assert min(lowest) >= d.ymin


def test_stable_run_is_not_flagged():
    case, s = make("dam", "wcsph", n_particles=200, duration=1.0)
    assert s.run(case.end_time, every=case.output_every).status == "completed"


def test_outputs_land_on_an_exact_grid():
    case, s = make("dam", "wcsph", n_particles=200, duration=0.5, output_every=0.1)
    times = []
    s.run(case.end_time, [lambda sv: times.append(sv.t)], every=case.output_every)
    k = np.arange(len(times))
    np.testing.assert_array_equal(np.asarray(times), k * case.output_every)
