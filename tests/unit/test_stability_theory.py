"""The stability theory of sphsweep/analysis/stability_theory.py: the linear (von Neumann) step
limit against textbook limits, the claim that the continuity-leapfrog is held only by its damping
terms while `verlet` (wcsph's default) is neutral to ω dt = 2, each checked against a solver run;
and the per-case prediction's time-step limits against the formulas they stand for."""

import math

import numpy as np
import pytest

from sphsweep.analysis.stability_theory import lattice_operators, linear_step_limit, predict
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
    steps (measured: ×0.3 and ×10³ by step 1000, then the compression guard)."""
    import numba

    from sphsweep.core.models import get_model, params
    from sphsweep.core.solver import Solver
    from sphsweep.core.state import FLUID, Domain
    from sphsweep.scenes.base import block, lattice

    numba.set_num_threads(1)
    n, c0 = 32, 10.0
    dx = 1.0 / n
    # The energy guard is off: the seeded noise is the only energy, and growing it is the point.
    # δ-SPH as the analysis models it, Molteni & Colagrossi's ∇²ρ: it has no term for the gradient
    # form (wcsph's default since 2026-12-24), with which leapfrog's noise at half this edge grew
    # ×19 in 2000 steps (measured; verlet's died away as here).
    model = get_model("wcsph").with_(timestep="fixed", guard_energy=0.0, integrator=integrator,
                                     delta_gradient=False, delta_hydrostatic=True)
    h = model.h_over_dx * dx
    edge = linear_step_limit(kernel=model.kernel, h=h, dx=dx, volume=dx * dx, c=c0, nu=0.0,
                             integrator=integrator, density="continuity", pressure="momentum",
                             viscosity="morris", delta=model.delta, av_alpha=model.av_alpha)
    growth = {}
    for factor in (0.5, 2.0):
        dom = Domain(0.0, 1.0, 0.0, 1.0, True, True)
        prm = params(model.with_(dt=factor * edge), dx=dx, mu=0.0, domain=dom, expected_speed=1.0,
                     c0=c0, gravity=(0.0, 0.0))
        v = 1e-6 * c0 * np.random.default_rng(1).standard_normal((n * n, 2))
        s = Solver(block(lattice(0, 1, 0, 1, dx), FLUID, model.rho0, model.rho0 * dx * dx, v=v),
                   dom, prm)
        v0 = np.abs(s.state.v).max()
        s.advance_to(math.inf, max_steps=2000)
        growth[factor] = (np.abs(s.state.v).max() / v0) if not s.finished else math.inf
    assert growth[0.5] < 10.0, growth
    assert growth[2.0] > 1e3, growth
