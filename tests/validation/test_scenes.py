"""The validation scenes against their references (docs/references.md §5), with the wcsph model.

Each scene has a small fast case in the default run and its ladder's resolution under
`-m validation` (`make validate`). Tolerances come from the resolution ladders
(`python -m sphsweep.bench.accuracy`, docs/accuracy.md), each stated beside its assertion with the
measured value; where the accuracy issue's target is missed the test holds the measured level, so
a regression fails it, and docs/accuracy.md says why the target is missed.
"""

import math

import numpy as np
import pytest

from sphsweep.core.models import get_model
from sphsweep.core.solver import Solver
from sphsweep.diagnostics import sample
from sphsweep.scenes import get_scene


def run(scene, model="wcsph", mu=None, model_changes=None, **kw):
    sc = get_scene(scene)
    m = get_model(model).with_(**(model_changes or {}))
    p = dict(sc.defaults, **kw)
    mu = sc.default_viscosity(m, **p) if mu is None else mu
    case = sc.build(m, mu, **p)
    s = Solver(case.particles, case.domain, case.params, case.emitters)
    times, recs = [], []

    def obs(sv):
        times.append(sv.t)
        recs.append(sample(sv, case))

    res = s.run(case.end_time, [obs], every=case.output_every)
    assert res.status == "completed", res.reason
    summary = case.summarize(np.array(times), recs, case) if case.summarize else {}
    return case, recs, summary


# ---------------------------------------------------------------- fast versions (default run)

def test_hydrostatic_small():
    # 10 × 10 particles, gravity eased in over 0.5 √(L/g), to 4 √(L/g): the gauge pressure
    # (averaged over the last quarter) against the model's own column at rest within 4 % of
    # ρ0 g H (measured 3.61 %, mean 0.57 %; 3.36 % against ρ0 g (H − y), 2026-12-24 with δ-SPH's
    # gradient form and the corrected Laplacian; 3.56 %, 0.60 % and 3.31 % before them, with no shift
    # within a support of the surface; 3.54 %, 0.72 % and 3.29 % before that; 2.35 % and 1.61 % at
    # h = 2.5 dx, the one ladder level h = 3 dx does worse: its support is 0.6 of the tank's
    # half-width here; the ladder's 20 × 20 and 40 × 40 at 8 √(L/g): 0.33 % and 0.26 %). 4 % fails
    # a gradient normalisation as poor as spiky's (5–8 %). It does not fail a lost wall correction
    # (Adami's hydrostatic term dropped from the wall pressure: 3.0 %, measured at 2.5 dx before
    # model.delta_hydrostatic): the fluid's pressure is set by the weight above it, whatever holds
    # it up; test_solver.py::test_column_at_rest_stays_at_rest and tests/regression catch that one.
    case, recs, s = run("hydrostatic", n_particles=100, ramp=0.5, duration=4.0)
    assert s["hydrostatic_error_max"] < 0.04
    assert s["hydrostatic_error_mean"] < 0.012
    # The pressure grows with depth: the probes read a monotone profile.
    p = recs[-1]["pressure_probe"]
    assert np.all(np.diff(p) > 0)


def test_poiseuille_small():
    # 20 across, to t = L²/ν, at wcsph's h = 3 dx with Morris's Laplacian corrected in the bulk
    # (model.operators=divergence_laplacian, the default since 2026-12-24): the start-up profiles
    # within 0.51 % of u_max, the steady one within 0.52 %, its centre 0.48 % slow (measured
    # 2026-12-24; 2.05 %, 1.96 % and 1.9 % slow at 10 across, where the support spans 0.3 of the
    # channel; 0.14 % steady at 40 across). Morris's sum uncorrected (the default until then) read
    # 1.17 % steady here, 1.2 % fast (its lattice sum 0.984 at 3 dx, 0.956 at 2.5 dx, where it was
    # 3.1–4.3 % at every resolution). 0.8 % holds the measured level and fails the uncorrected sum.
    case, recs, s = run("poiseuille", n_particles=400)
    assert s["profile_error_startup"] < 0.008
    assert s["profile_error_steady"] < 0.008
    assert 0.99 < s["u_centre_ratio"] < 1.01


def test_taylor_green_early_decay():
    # 50 × 50 at Re = 100 from the lattice (jitter 0: before it breaks up at t ≈ 0.1 L/U), over
    # t ≤ 0.05 L/U: the kinetic-energy decay rate within 1.75 % of 16π²/Re, velocity L1 error
    # 0.164 % (measured 2026-12-24 with wcsph's defaults, the corrected divergence and Laplacian,
    # δ-SPH's gradient form; 1.56 % and 0.45 % with the Laplacian uncorrected and Molteni &
    # Colagrossi's δ-SPH, the default until then; with the standard divergence and the whole
    # artificial term 4.5 % and 1.03 %). From the scene's default start (± 0.1 dx) the window
    # reads 2.08 % and 0.41 % (the start-up's adjustment); the full run to t = 1 is make accuracy's
    # (0.15 %, docs/accuracy.md). 2.3 % and 0.3 % hold the measured level and fail both of those.
    case, recs, s = run("taylor_green", duration=0.05, output_every=0.01, jitter=0.0)
    assert s["ke_decay_rate_error"] < 0.023
    assert s["velocity_l1_error_max"] < 0.003


def test_martin_moyce_small():
    # 312 particles to T = 3.2: the front runs ahead of the data by 8.73 % on average and 11.22 % at
    # most over the 4 data points with T ≤ 3 (measured 2026-12-24 with δ-SPH's gradient form and
    # the corrected Laplacian; 8.83 % and 11.34 % before them, with the corrected divergence by
    # default and no shift within a support of the free surface; 8.05 % and 10.74 % with the
    # shift there; 8.19 % and 10.82 % with the standard divergence at fceb40f, h = 3 dx, no pressure clamp;
    # 10.9 % and 13.4 % with the clamp, at 80c435c; 11–13 % at 1,250 and 5,000),
    # below Ritter's shallow-water bound 1 + 2T. The run is deterministic (the same cached machine
    # code, the same result on 1 or 2 threads), so the margin is not for noise: 9.5 % and 12 %
    # hold the measured level and fail a change that moves the front by more than ~0.7 % of its
    # position (0.03 a at T = 3) further from the data. Times are T = t √(2g/a) with the
    # model's own g, so this test cannot see g itself (tests/unit/test_si_references.py does).
    case, recs, s = run("martin_moyce", n_particles=312, duration=3.2)
    assert s["front_error_points"] >= 4
    assert s["front_error_mean"] < 0.095
    assert s["front_error_max"] < 0.12
    T = np.array([r["t_nondim"] for r in recs])
    z = np.array([r["front_z_over_a"] for r in recs])
    late = T > 0.5
    assert np.all(z[late] < 1 + 2 * T[late])


def test_fig1_stream_bulk_density():
    # A Fig. 1 case: single_stream, 500 particles, μ = 0.25 Pa·s, to 8 √(L/g). The 99th
    # percentile of |ρ − ρ0|/ρ0 over the bulk: its median over the outputs 0.46 %, its peak (an
    # impact, one output long) 3.44 %, every particle's error 3.5 % at most (measured 2026-12-24
    # with wcsph's defaults, δ-SPH's gradient form between whole supports and the corrected
    # Laplacian; 0.53 %, 4.66 % and 4.75 % with the gradients in every pair; 0.46 %, 2.95 %, 3.2 %
    # before, with the corrected divergence, no shift within a support of the surface;
    # 0.46 %, 3.29 %, 3.5 % with the shift there; 0.47 %, 3.01 %, 3.1 % with the standard divergence;
    # 0.37 %, 3.11 %, 3.7 % at df83e2a; with δ-SPH as published 0.34 %, 2.50 %, 4.4 %;
    # particle shifting A = 2 at CFL 0.5 with the compressed sound speed;
    # 0.38 %, 3.49 %, 3.6 % at CFL 0.375; without shifting 0.33 %, 2.13 %, 4.4 %). With the
    # pressure clamp p ≥ 0 (wcsph's default before f3c230c) they were 0.77 %, 32 % and 53 %: a
    # particle whose continuity density fell in the falling jet kept the deficit in the pool. The
    # bounds: the median 0.6 %, the peak 4 %, every particle 5 %; each fails the clamp. (The other
    # five cases peak at 0.9-3.6 %: docs/accuracy.md "δ-SPH and the tank at rest".)
    case, recs, s = run("single_stream", mu=0.25)
    p99 = np.array([r["density_error_bulk_p99"] for r in recs])
    assert np.nanmedian(p99) < 0.006
    assert np.nanmax(p99) < 0.04
    assert max(r["density_error_max"] for r in recs) < 0.05


# ---------------------------------------------------------------- ladder resolutions (slow)

@pytest.mark.validation
def test_martin_moyce_5000():
    # 5,000 particles: measured 13.5 % mean (max 16.8 %) over T ≤ 3 at wcsph's h = 3 dx (2026-12-24;
    # 13.6 % and 17.0 % before δ-SPH's gradient form and the corrected Laplacian; 13.3 % and
    # 16.3 % with the shift up to the surface's support, 13.6 % and 16.4 % with the standard
    # divergence), the front
    # ahead of the data (no gate-release lag modelled; 13.9 % and 17.4 % at 2.5 dx, 15.5 % and 19 %
    # with the pressure clamp). 15 % and 18 % hold the level within ~1.5 points.
    case, recs, s = run("martin_moyce", n_particles=5000)
    assert s["front_error_mean"] < 0.15
    assert s["front_error_max"] < 0.18


def test_a_tank_at_rest_stays_at_its_pressure():
    # 20 × 20 for 8 and 16 √(L/g). Molteni & Colagrossi's δ-SPH alone (delta_hydrostatic=false)
    # lowers the floor's pressure without end: hydrostatic_error_max 0.57 % at 4, 3.5 % at 8,
    # 7.7 % at 16 √(L/g), drift −0.75 % of ρ0 g H per √(L/g) at 8 (measured; docs/accuracy.md
    # "δ-SPH and the tank at rest"; those at h = 2.5 dx; at wcsph's 3 dx 6.6 % at 8, drift −0.83 %).
    # wcsph's gradient form (the default since 2026-12-24: the gradients between whole supports, the
    # hydrostatic part out elsewhere) reads 0.352 % at 8, 0.389 % at 16, drift +0.022 % and +0.011 %
    # per √(L/g); the hydrostatic part out everywhere (delta_hydrostatic, the default until then)
    # 0.335 % and 0.322 %, drift +0.026 % and +0.010 % (2026-12-22, no shift within a support of the surface; with the shift
    # there 0.66 % and 0.84 %, drift +0.09 % and +0.03 %; 2.02 % and 2.55 % at 2.5 dx: the standard
    # gradient's own error, steady). Half a point between the two fails the published term's drift
    # eight times over; 0.6 % at most fails the shift under the surface; 0.4 % per √(L/g) fails
    # the published term's drift measure, half of it.
    errors, drifts = [], []
    for d in (8.0, 16.0):
        s = run("hydrostatic", n_particles=400, duration=d)[2]
        errors.append(s["hydrostatic_error_max"])
        drifts.append(s["hydrostatic_drift"])
    assert abs(errors[1] - errors[0]) < 0.005, errors
    assert max(errors) < 0.006, errors
    assert max(abs(d) for d in drifts) < 0.004, drifts
    # The measure sees the published term's drift (a transient could pass the error alone).
    s = run("hydrostatic", n_particles=400, model_changes=dict(delta_gradient=False))[2]
    assert s["hydrostatic_drift"] < -0.004, s["hydrostatic_drift"]


@pytest.mark.validation
def test_hydrostatic_1600():
    # 40 × 40 to 8 √(L/g) against the model's own column at rest: measured 0.296 % at wcsph's
    # h = 3 dx (issue 15's target 0.5 %), 0.249 % against ρ0 g (H − y), drift +0.025 % per √(L/g)
    # (2026-12-24, δ-SPH's gradient form; 0.256 %, 0.21 % and +0.017 % before it, 2026-12-22, no
    # shift within a support of the surface: with the shift there 0.536 %, the
    # probe a support under the surface high, and 0.29 %); at 2.5 dx 2.00 % (the gradient's lattice
    # sum 0.967 there, 0.997 at 3 dx). 0.4 % and 0.3 % hold it and fail the shift under the
    # surface; 0.2 % per √(L/g) fails the published δ-SPH's drift (−0.52 %, its error 3.2 %).
    case, recs, s = run("hydrostatic", n_particles=1600)
    assert s["hydrostatic_error_max"] < 0.004
    assert s["hydrostatic_error_incompressible_max"] < 0.003
    assert abs(s["hydrostatic_drift"]) < 0.002


@pytest.mark.validation
def test_poiseuille_1600():
    # 40 across at wcsph's h = 3 dx with Morris's Laplacian corrected in the bulk: measured 0.139 %
    # steady, 0.093 % in start-up (2026-12-24; 1.50 % steady with the sum uncorrected, Wendland's
    # lattice sum 0.984, the default until then). 0.25 % and 0.2 % hold it and fail that.
    case, recs, s = run("poiseuille", n_particles=1600)
    assert s["profile_error_steady"] < 0.0025
    assert s["profile_error_startup"] < 0.002


@pytest.mark.validation
def test_taylor_green_10000_early_decay():
    # 100 × 100 from the lattice over t ≤ 0.05 L/U: measured 2.00 %, velocity L1 0.156 %
    # (2026-12-24, δ-SPH's gradient form and the corrected Laplacian; 0.94 % and 0.21 % with
    # Morris's sum uncorrected, whose 1.6 % shortfall offsets the start-up's loss; 1.6 % with the
    # standard divergence). 2.3 % and 0.2 % hold the level; the full run's error is 0.37 % here.
    case, recs, s = run("taylor_green", n_particles=10000, duration=0.05, output_every=0.01, jitter=0.0)
    assert s["ke_decay_rate_error"] < 0.023
    assert s["velocity_l1_error_max"] < 0.002
