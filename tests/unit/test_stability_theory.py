"""The stability theory of sphsweep/analysis/stability_theory.py: the linear (von Neumann) step
limit against textbook limits, the claim that the continuity-leapfrog is held only by its damping
terms while `verlet` (wcsph's default) is neutral to ω dt = 2, each checked against a solver run;
and the per-case prediction's time-step limits against the formulas they stand for."""

import math

import numpy as np
import pytest

from sphsweep.analysis.stability_theory import (CORRECTED_DIVERGENCE, lattice_operators, linear_step_limit,
                                                predict)
from sphsweep.core.timestep import limits_py

# A lattice of unit spacing, unit sound speed: dt comes out in units of dx/c.
LATTICE = dict(h=2.5, dx=1.0, volume=1.0, c=1.0, pressure="momentum", viscosity="morris")


def omega_max(kernel, density="summation", h=2.5):
    ops = lattice_operators(kernel, h, 1.0, 1.0)
    g = ops["G"] * (ops["G"] if density == "continuity" else ops["G_rho"])
    return math.sqrt(np.maximum(g.sum(1), 0).max())


@pytest.mark.parametrize("kernel", ["muller2d", "wendland2d"])
def test_undamped_leapfrog_holds_to_omega_dt_2(kernel):
    # Kick-drift-kick on an undamped oscillator is stable exactly for ω dt ≤ 2.
    dt = linear_step_limit(kernel=kernel, **LATTICE, nu=0.0, integrator="leapfrog",
                           density="summation", delta=0.0, av_alpha=0.0, tol=1e-9)
    assert dt * omega_max(kernel) == pytest.approx(2.0, rel=1e-4)


def test_paper_scheme_holds_to_omega_dt_2_over_root_3():
    # The report's X̃ = X + dt V, X' = X̃ + dt² a(X̃), V' = (X' − X)/dt on an oscillator has the
    # amplification matrix [[1 − z², 1 − z²], [−z², 1 − z²]] (z = ω dt): stable up to z² = 4/3.
    kw = dict(kernel="muller2d", h=1.75, dx=1.0, volume=1.0, c=1.0, pressure="muller",
              viscosity="muller", nu=0.0, delta=0.0, av_alpha=0.0, tol=1e-9)
    dt = linear_step_limit(**kw, integrator="paper", density="summation")
    om = omega_max("muller2d", h=1.75) / math.sqrt(2)  # Müller's (p_i + p_j)/2 halves ω²
    assert dt * om == pytest.approx(2 / math.sqrt(3), rel=1e-4)


def test_paper_viscous_limit_is_two_over_the_largest_rate():
    # With (almost) no pressure, Müller's viscosity under the report's scheme is V' = V(1 − λ dt):
    # stable for λ dt ≤ 2, λ = ν max_k L(k).
    nu = 1.0
    kw = dict(kernel="muller2d", h=1.75, dx=1.0, volume=1.0, c=1e-6, pressure="muller",
              viscosity="muller", nu=nu, delta=0.0, av_alpha=0.0, tol=1e-9)
    dt = linear_step_limit(**kw, integrator="paper", density="summation")
    lam = nu * lattice_operators("muller2d", 1.75, 1.0, 1.0)["L"].max()
    assert dt * lam == pytest.approx(2.0, rel=1e-3)


@pytest.mark.parametrize("kernel", ["muller2d", "wendland2d"])
def test_continuity_leapfrog_needs_its_damping(kernel):
    # ρ kicked beside v makes the acoustic pair (v, ρ) forward Euler: undamped, some mode grows at
    # any step (here by more than 1e-9 per step already at dt = 1 % of the CFL step).
    base = dict(kernel=kernel, **LATTICE, nu=0.0, integrator="leapfrog", density="continuity")
    cfl_step = 0.125 * 2.5  # cfl · h / c with h = 2.5 dx
    assert linear_step_limit(**base, delta=0.0, av_alpha=0.0, tol=1e-9) < 0.01 * cfl_step
    # δ-SPH (0.1) and artificial viscosity (0.02) give it an edge right at the published CFL
    # coefficient: 1.01 of it for Wendland, 1.06 for Müller's spiky (tol 1e-3, computed).
    edge = linear_step_limit(**base, delta=0.1, av_alpha=0.02) / cfl_step
    assert 0.85 < edge < 1.15
    # Viscosity adds damping: at ν = 0.5 c dx the edge is well above it.
    assert linear_step_limit(**{**base, "nu": 0.5}, delta=0.1, av_alpha=0.02) / cfl_step > 2.0


@pytest.mark.parametrize("kernel", ["muller2d", "wendland2d"])
def test_continuity_verlet_holds_to_omega_dt_2(kernel):
    # ρ updated from the half-step velocities before the force: Störmer–Verlet for the acoustic
    # pair, neutral up to ω dt = 2 like kick–drift–kick on an oscillator, with no damping at all.
    base = dict(kernel=kernel, **LATTICE, nu=0.0, integrator="verlet", density="continuity")
    dt = linear_step_limit(**base, delta=0.0, av_alpha=0.0, tol=1e-9)
    assert dt * omega_max(kernel, "continuity") == pytest.approx(2.0, rel=1e-4)
    # δ-SPH's explicit diffusion then sets the edge, still far above the CFL step: 5.48 of it for
    # Wendland, 6.06 for spiky (computed).
    cfl_step = 0.125 * 2.5
    assert linear_step_limit(**base, delta=0.1, av_alpha=0.02) / cfl_step > 4.0


def test_gradient_form_cancels_the_diffusion_of_smooth_modes_only():
    # δ-SPH's gradient form vanishes for a linear density: for a plane wave its lagged term Dg
    # cancels Molteni & Colagrossi's 2D to second order in k dx, while the lattice's shortest mode,
    # k = (π, π)/dx, has a renormalised gradient of 0 and keeps all of 2D.
    ops = lattice_operators("wendland2d", 3.0, 1.0, 1.0, nk=64)
    k, ratio = ops["k"], ops["Dg"] / (2.0 * ops["D"])
    k1 = math.pi / 64
    on_axis = lambda n: int(np.argmin(np.abs(k[:, 0] - n * k1) + np.abs(k[:, 1])))  # noqa: E731
    e1, e2 = 1.0 - ratio[on_axis(1)], 1.0 - ratio[on_axis(2)]
    assert 0.0 < e1 < 2e-3  # 1.2e-3 at k dx = π/64 (computed)
    assert math.log2(e2 / e1) == pytest.approx(2.0, abs=0.05)
    corner = int(np.argmax(k.sum(1)))
    assert abs(ratio[corner]) < 1e-12 and ops["D"][corner] > 0
    # The corrected divergence's moment: the Wendland gradient's sum, 0.9974 of the exact at 3 dx.
    assert ops["P"] == pytest.approx(0.9974 * np.eye(2), abs=5e-5)


@pytest.mark.parametrize("name, mu", [("wcsph", 10.0), ("wcsph", 0.0), ("paper", 1.0)])
def test_predicted_limits_are_the_time_steps_own(name, mu):
    # predict takes the CFL, viscous and force limits from core/timestep.py, the one place they
    # are written; held here against the formulas of its docstring, at rest (v = 0, a = g) and
    # with the scene's expected speed in the CFL limit.
    from sphsweep.core.models import get_model
    from sphsweep.scenes import get_scene

    model = get_model(name)
    case = get_scene("dam").build(model, mu, n_particles=120)
    prm = case.params
    p = predict(model, prm, case.info)
    c = prm.c0 if model.eos == "tait" else math.sqrt(prm.k_gas)
    cfl = prm.cfl * prm.h / c
    visc = prm.visc_number * prm.h ** 2 / (prm.mu / prm.rho0) if mu > 0 else math.inf
    force = prm.force_number * math.sqrt(prm.h / math.hypot(prm.gx, prm.gy))
    assert p["sound_speed"] == pytest.approx(c, rel=1e-14)
    assert p["dt_cfl0"] == pytest.approx(cfl, rel=1e-14)
    assert p["dt_visc"] == pytest.approx(visc, rel=1e-14)
    assert p["dt_force0"] == pytest.approx(force, rel=1e-14)
    assert p["dt_adaptive0"] == min(p["dt_cfl0"], p["dt_visc"], p["dt_force0"])
    flow = prm.cfl * prm.h / (c + case.info["expected_speed"])
    assert p["dt_adaptive_flow"] == pytest.approx(min(flow, visc, force), rel=1e-14)
    limits = {"cfl": cfl, "viscous": visc, "force": force}
    assert p["limit_at_rest"] == min(limits, key=limits.get)
    # In compressed fluid the CFL limit takes the sound speed there (Tait: c0 (ρ/ρ0)³ at γ = 7).
    c_comp = c * (1.2 ** 3 if model.eos == "tait" else 1.0)
    assert limits_py(0.0, 1.0, prm, compression=0.2)["dt_cfl"] == pytest.approx(
        prm.cfl * prm.h / c_comp, rel=1e-14)


@pytest.mark.slow
@pytest.mark.parametrize("integrator", ["leapfrog", "verlet"])
def test_periodic_box_grows_where_the_theory_says(integrator):
    """A periodic box of wcsph fluid at rest (no gravity), seeded with velocities of 1e-6 c0: at half
    the predicted edge the noise dies away, at twice it grows by orders of magnitude within 2000
    steps. wcsph's δ-SPH is the gradient form, whose lagged gradients the analysis models: leapfrog's
    edge with it is 0.33 of the edge with Molteni & Colagrossi's term (at half of which its noise
    grew ×19). Measured (python -m sphsweep.bench.periodic_box): leapfrog ×0.43 and ×5,110,
    verlet ×0.056 and diverged."""
    from sphsweep.bench.periodic_box import box_model, edge, growth

    model = box_model(integrator)  # wcsph's δ-SPH: the gradient form
    assert model.delta_gradient and model.operators in CORRECTED_DIVERGENCE  # what is modelled
    dt = edge(model)
    grown = {f: growth(model, f * dt) for f in (0.5, 2.0)}
    assert grown[0.5] < 10.0, grown
    assert grown[2.0] > 1e3, grown


@pytest.mark.slow
def test_periodic_box_command_writes_what_it_measured(tmp_path):
    """`python -m sphsweep.bench.periodic_box` on a 16 × 16 box, 300 steps, verlet with both δ-SPH
    forms: each line holds its scheme's edge (CFL 0.606 and 0.668, as the analysis gives them) and
    the noise's growth, dying away at half the edge (×0.24 and ×0.23, measured) and diverging at
    twice it (null)."""
    import json

    from sphsweep.bench.periodic_box import main

    out = tmp_path / "box.jsonl"
    main(["--n", "16", "--steps", "300", "--integrators", "verlet", "--factors", "0.5", "2",
          "--out", str(out)])
    rows = {r["delta_gradient"]: r for r in map(json.loads, out.read_text().splitlines())}
    assert rows[True]["edge_cfl"] == pytest.approx(0.6062, rel=1e-3)
    assert rows[False]["edge_cfl"] == pytest.approx(0.6684, rel=1e-3)
    for r in rows.values():
        assert r["growth"]["0.5"] < 0.5 and r["growth"]["2.0"] is None, r
