"""Adversarial starts: each either runs, and then obeys physics (no energy from nowhere, no fluid
through the walls), or is stopped by the guard that its start should trip, with that guard's reason.

A 200-particle dam (both models, 0.5 √(L/g)); about 0.1 s a case once the core is compiled.
"""

import math

import numpy as np
import pytest

from sphsweep.core.models import get_model
from sphsweep.core.params import EOS, STATUS_REASONS
from sphsweep.core.solver import Solver
from sphsweep.core.state import FLUID
from sphsweep.diagnostics import sph_interpolate
from sphsweep.scenes import get_scene

# How close to a wall line the wcsph wall particles let fluid come. Fluid at rest sits 0.5 dx in
# front of the line (the first wall row is 0.5 dx behind it); impacts bring it to 0.23–0.31 dx
# (measured: the dam break of test_solver.py::test_dam_break_no_leak, these starts). 0.1 dx fails a
# wall that lets a particle reach its line, where only the backstop (which acts at the line, and
# counts) would stop it.
WALL_GAP = 0.1
# Energy may only fall (viscosity, artificial viscosity) in a closed tank with no sources; the
# time integrator could add a little. Measured: after t = 0 it never came above 0.99998 of the
# start in these runs. 1e-4 of it is under a tenth of the elastic energy a hydrostatic start stores
# (g H / (3 c0²) = 1/600 of the potential energy with c0 = 10 √(2 g H)).
ENERGY_TOL = 1e-4


def build(model, **kw):
    case = get_scene("dam").build(get_model(model), 0.25, n_particles=200, duration=0.5, **kw)
    return case


def overlap(case):
    f = np.flatnonzero(case.particles.kind == 0)
    case.particles.x[f[1]] = case.particles.x[f[0]]
    case.particles.x[f[3]] = case.particles.x[f[2]]


def into_wall(case):
    # Within half a spacing of the wall line, or on it: the walls push them back in. The first
    # five are the bottom row's first five, all put on one point 0.4 dx behind the left wall line.
    f = np.flatnonzero(case.particles.kind == 0)
    case.particles.x[f[:5], 0] = case.domain.xmin - 0.4 * case.info["dx"]
    case.particles.x[f[5:10], 1] = case.domain.ymin


def outside_walls(case):
    f = np.flatnonzero(case.particles.kind == 0)
    case.particles.x[f[:5], 0] = case.domain.xmin - 0.05 * case.info["L"]


def one_cell(case):
    f = np.flatnonzero(case.particles.kind == 0)
    rng = np.random.default_rng(0)
    case.particles.x[f] = 0.5 * case.info["L"] + 1e-3 * case.info["dx"] * rng.uniform(size=(f.size, 2))


def huge_speed(case):
    f = case.particles.kind == 0
    case.particles.v[f] = [1e3 * case.info["expected_speed"], 0.0]


def non_finite(case):
    f = np.flatnonzero(case.particles.kind == 0)
    case.particles.x[f[0]] = [np.inf, np.nan]


STARTS = {"overlapping": overlap, "on_walls": into_wall, "outside_walls": outside_walls, "all_in_one_cell": one_cell,
          "huge_speeds": huge_speed, "non_finite_position": non_finite}


def internal_energy(rho, prm):
    """Internal (elastic) energy per unit mass (J/kg) of the model's EOS at density rho:
    e(ρ) = ∫_ρ0^ρ p(ρ')/ρ'² dρ'. Tait p = B((ρ/ρ0)^γ − 1), B = ρ0 c0²/γ (zero below ρ0 where the
    pressure is clamped at 0); ideal gas p = k(ρ − ρ0): e = k(ln(ρ/ρ0) + ρ0/ρ − 1)."""
    rho0 = prm.rho0
    if prm.eos == EOS["tait"]:
        b, gam = rho0 * prm.c0**2 / prm.gamma, prm.gamma
        r = np.maximum(rho, rho0) if prm.clamp_pressure else rho
        f = lambda x: b * (x ** (gam - 1) / ((gam - 1) * rho0**gam) + 1.0 / x)  # noqa: E731
        return f(r) - f(rho0)
    k = prm.k_gas
    return k * (np.log(rho / rho0) + rho0 / rho - 1.0)


def total_energy(st, prm):
    """Kinetic + potential (from the floor, in the gravity the run applies) + internal energy of the
    active fluid (J/m)."""
    f = st.fluid
    m, x, v, rho = st.mass[f], st.x[f], st.v[f], st.rho[f]
    return float((0.5 * m * (v**2).sum(1) - m * (prm.gx * x[:, 0] + prm.gy * (x[:, 1] - prm.ymin))
                  + m * internal_energy(rho, prm)).sum())


def run(case, every_fraction=0.25):
    """Run the case, recording at every output (every `every_fraction` of the scene's cadence, and
    at t = 0 after the first force evaluation) the total energy, the fluid's closest approach to
    each wall (left, right, floor, wall top) in spacings, the column's top (highest particle +
    dx/2, m) and the pressure at the back corner of the floor (Pa, probe at (dx/2, dx/2))."""
    s = Solver(case.particles, case.domain, case.params, case.emitters)
    dx, W, top = case.info["dx"], case.info["tank_width"], case.info["wall_height"]
    corner = np.array([[0.5 * dx, 0.5 * dx]])
    rec = dict(t=[], energy=[], gap=[], top=[], p_corner=[])

    def watch(sv):
        x = sv.state.x[sv.state.fluid]
        rec["t"].append(sv.t)
        rec["energy"].append(total_energy(sv.state, case.params))
        rec["gap"].append([x[:, 0].min() / dx, (W - x[:, 0].max()) / dx, x[:, 1].min() / dx,
                           (top - x[:, 1].max()) / dx])
        rec["top"].append(x[:, 1].max() + 0.5 * dx)
        rec["p_corner"].append(sph_interpolate(sv.state, corner, sv.state.p, case.params.h)[0])

    res = s.run(case.end_time, [watch], every=every_fraction * case.output_every)
    return s, res, {k: np.asarray(v) for k, v in rec.items()}


@pytest.mark.parametrize("model", ["wcsph", "paper"])
def test_energy_helper_is_the_eos_integral(model):
    # The internal energy used by the budgets below against a direct quadrature of ∫ p/ρ² dρ
    # (trapezoid on 20,001 points: relative error ~1e-9; 1e-6 leaves room).
    prm = build(model).params
    rho = prm.rho0 * np.array([0.97, 1.0, 1.003, 1.03])
    if model == "wcsph":
        b = prm.rho0 * prm.c0**2 / prm.gamma
        floor = 0.0 if prm.clamp_pressure else -np.inf  # wcsph runs unclamped (models.py)
        pressure = lambda g: np.maximum(b * ((g / prm.rho0) ** prm.gamma - 1), floor)  # noqa: E731
    else:
        pressure = lambda g: prm.k_gas * (g - prm.rho0)  # noqa: E731
    direct = [np.trapezoid(pressure(g) / g**2, g) for g in (np.linspace(prm.rho0, r, 20001) for r in rho)]
    scale = np.abs(direct).max()
    np.testing.assert_allclose(internal_energy(rho, prm), direct, rtol=1e-6, atol=1e-9 * scale)


@pytest.mark.parametrize("model", ["wcsph", "paper"])
@pytest.mark.parametrize("start, reason", [
    # 1000 × the expected speed: far past the speed guard (c0 = 10 × the expected speed for
    # wcsph; 10 × max(V_max, √k, expected) for paper).
    ("huge_speeds", "runaway speed"),
    # An infinite/NaN position.
    ("non_finite_position", "non-finite"),
    # 0.05 L outside the left wall = 2 dx, past the leak guard's margin of 0.5 dx.
    ("outside_walls", "left the domain"),
])
def test_invalid_start_is_refused_before_any_step(model, start, reason):
    # The start state itself trips the guard in the scan that follows the first force evaluation:
    # nothing is stepped (steps == 0), and the reason names the guard.
    case = build(model)
    STARTS[start](case)
    res = Solver(case.particles, case.domain, case.params, case.emitters).run(
        case.end_time, every=case.output_every)
    assert res.status == "diverged" and reason in res.reason, res
    assert res.reason in STATUS_REASONS.values()
    assert res.steps == 0 and res.t == 0.0


@pytest.mark.parametrize("model", ["wcsph", "paper"])
def test_overlapping_pairs_run_without_making_energy_or_leaking(model):
    # Two pairs of particles on the same spot (a doubled mass there, a density spike under the
    # summation form). Physically harmless: the run completes, the total energy (kinetic +
    # potential + the EOS's internal energy, which the compressed start holds) never rises above
    # its start (ENERGY_TOL), and the fluid stays in the tank: wcsph's wall particles keep it
    # WALL_GAP off every wall line with no backstop catch (measured 0.31 dx); paper's clamped walls
    # put a crossing particle on the line itself, so there the bound is the line (measured:
    # particles on the floor line, 30 dx from the right wall).
    # (The pairs never separate: ∇W vanishes at r = 0 and both see the same neighbours.)
    case = build(model)
    overlap(case)
    s, res, r = run(case)
    assert res.status == "completed", res.reason
    assert r["energy"].max() <= r["energy"][0] * (1 + ENERGY_TOL), r["energy"].max() / r["energy"][0]
    margin = WALL_GAP if model == "wcsph" else 0.0
    assert r["gap"].min() >= margin, r["gap"].min(0)
    assert res.wall_catches == 0


def test_particles_started_in_the_wall_are_pushed_back_wcsph():
    # wcsph: five particles on one point 0.4 dx behind the left wall line, five more on the floor
    # line. The backstop puts the five behind the line back on it in the first step (exactly 5
    # catches, and none later), then the wall particles and the contact force push everything in:
    # after the first output every particle is WALL_GAP off every wall line (measured 0.23 dx).
    # (No energy bound here: the start stores energy in the wall contact and the walls' pressure
    # that no budget counts; it gains 7 % on its way out of the wall, measured.)
    case = build("wcsph")
    into_wall(case)
    s, res, r = run(case)
    assert res.status == "completed", res.reason
    assert res.wall_catches == 5
    assert r["gap"][1:].min() >= WALL_GAP, r["gap"][1:].min(0)


def test_particles_started_in_the_wall_paper_trip_the_energy_guard():
    # paper: the same start makes a pressure kick at the clamped wall that, in the first step,
    # gives the fluid more than twice the kinetic energy that was there to be had (potential +
    # the ideal gas's internal energy; measured KE 4.5 × that). Energy from nowhere is the energy
    # guard's case: it, and no other, stops the run after exactly one step.
    case = build("paper")
    into_wall(case)
    s, res, r = run(case)
    assert res.status == "diverged" and "kinetic energy" in res.reason, res
    assert res.steps == 1
    available = r["energy"][0]  # at t = 0, with the summation density of the start
    f = s.state.fluid
    ke = float((0.5 * s.state.mass[f] * (s.state.v[f] ** 2).sum(1)).sum())
    assert ke > 2 * available, ke / available


def test_all_in_one_cell_wcsph_blows_up_within_two_steps():
    # 200 particles within 1e-3 dx of one point. The continuity density starts from the
    # lattice's hydrostatic values, so the start looks sound to the guards; the pile's pair terms
    # (r ≪ dx) then fling particles out within two steps. With the standard divergence the pile
    # compressed and the compression guard (ρ > 1.3 ρ0) stopped it after the first step (measured
    # at CFL 0.5 with the compressed sound speed; at 0.375 with c0 the speed guard too, which the
    # scan reports first). With the corrected divergence (the default since 2026-12-22) the pile's
    # M_i is nearly zero, its inverse makes the divergence huge, and the first step flings the
    # particles out at 150 × c0 with densities from −294 to 442 kg/m³ (measured): the speed guard
    # stops it. Either way it is stopped, not run to the end.
    case = build("wcsph")
    one_cell(case)
    s, res, r = run(case)
    assert res.status == "diverged" and 1 <= res.steps <= 2, res
    f = s.state.fluid
    speed = np.hypot(*s.state.v[f].T).max()
    if "runaway speed" in res.reason:
        assert speed > case.params.c0
    else:
        assert "compression" in res.reason, res
        assert s.state.rho[f].max() > 1.3 * case.params.rho0


def test_all_in_one_cell_paper_trips_the_compression_guard_at_once():
    # paper: summation density sees the pile at once, ρ = N m W(0) with poly6's 2D constant,
    # W(0) = 4/(π h²) (Müller et al. 2003 in 2D): 83.7 ρ0 for these 200 particles, past the report
    # model's compression guard (50 ρ0, set for a gas that compresses several-fold under its own
    # weight). Stopped before any step; the density at the stop is the pile's to 1e-5 (the scatter
    # of 1e-3 dx changes W by ~1e-7 of W(0)).
    case = build("paper")
    one_cell(case)
    s, res, r = run(case)
    assert res.status == "diverged" and "compression" in res.reason, res
    assert res.steps == 0
    f = s.state.fluid
    pile = f.sum() * s.state.mass[f][0] * 4.0 / (math.pi * case.params.h**2)
    assert s.state.rho[f].max() == pytest.approx(pile, rel=1e-5)
    assert pile > 51 * case.params.rho0


def test_column_taller_than_the_walls_of_the_fig1_tank_runs_wcsph():
    # The tank's walls are 3 L high; a column of 2.9 L (2.875 m at this spacing, 0.25 m wide) is the
    # tallest the config allows. At release its base pressure is ρ g H in Pa (literal 1000 × 9.81):
    # the scene starts it hydrostatic; the probe at (dx/2, dx/2), in the back corner, reads
    # 1000 × 9.81 × (H − dx/2) within 1 % at t = 0 (measured 3e-5; a g of 9.0 is 8 % off).
    # Then a column 11.5 × as tall as wide is held up only within about a width of the floor
    # (incompressible theory: the pressure decays as e^(−π y / 2a)), so its top falls nearly freely:
    # by the end (0.5 √(L/g)) between 80 % and 100 % of ½ × 9.81 × t² (measured 84.8 % on
    # 2026-12-24 with δ-SPH's gradient form and the corrected Laplacian, 90 % before; the rest is
    # lost to the acoustic unloading time and the free surface's pressure gradient).
    # Energy never above its start (ENERGY_TOL), nothing within WALL_GAP of a wall, no catch.
    case = build("wcsph", column_height=2.9)
    dx = case.info["dx"]
    H = case.particles.x[case.particles.kind == FLUID, 1].max() + 0.5 * dx
    s, res, r = run(case)
    assert res.status == "completed", res.reason
    assert r["t"][0] == 0.0
    assert r["p_corner"][0] == pytest.approx(1000.0 * 9.81 * (H - 0.5 * dx), rel=0.01)
    drop, free = H - r["top"][-1], 0.5 * 9.81 * r["t"][-1] ** 2
    assert 0.8 * free <= drop <= free, drop / free
    assert r["energy"].max() <= r["energy"][0] * (1 + ENERGY_TOL)
    assert r["gap"].min() >= WALL_GAP, r["gap"].min(0)
    assert res.wall_catches == 0


def test_column_taller_than_the_walls_of_the_fig1_tank_runs_paper():
    # The report's model, the same 2.9 L column (in its units: L = 5, ρ0 = 1, g = 0.00981, Table 1).
    # Its gas (p = k(ρ − ρ0), k = 0.005) would have to be compressed to 1 + ρ0 g H / k ≈ 29 ρ0 to
    # carry the column: it cannot, so the column falls. The back corner never feels more than 5 %
    # of ρ0 g H (measured 0.6 %), and the top falls by 25–100 % of free fall ½ × 0.00981 × t²
    # (measured 52 %: the report's viscosity, 0.25 at this scale, drags it on the back wall). The
    # run completes, energy never above its start, the fluid inside the clamped walls (bound: the
    # lines themselves).
    case = build("paper", column_height=2.9)
    dx = case.info["dx"]
    H = case.particles.x[case.particles.kind == FLUID, 1].max() + 0.5 * dx
    s, res, r = run(case)
    assert res.status == "completed", res.reason
    assert r["p_corner"].max() < 0.05 * 1.0 * 0.00981 * H
    drop, free = H - r["top"][-1], 0.5 * 0.00981 * r["t"][-1] ** 2
    assert 0.25 * free <= drop <= free, drop / free
    assert r["energy"].max() <= r["energy"][0] * (1 + ENERGY_TOL)
    assert r["gap"].min() >= 0.0, r["gap"].min(0)
