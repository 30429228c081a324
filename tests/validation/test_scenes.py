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
    # ρ0 g H (measured 3.56 %, mean 0.60 %; 3.31 % against ρ0 g (H − y), 2026-12-22 with no shift
    # within a support of the surface; 3.54 %, 0.72 % and 3.29 % before; 2.35 % and 1.61 % at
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
    # 10 across, to t = L²/ν, at wcsph's h = 3 dx: the start-up profiles within 1.63 % of u_max,
    # the steady one within 1.50 %, its centre 0.28 % slow (measured 2026-12-22, the corrected
    # divergence by default; 1.66 %, 1.55 % and 0.44 % with the standard one; 1.17 % and 1.2 % fast
    # at 20 across). At h = 2.5 dx, wcsph's until the change to 3, the steady profile was 3.1–4.3 % too
    # fast at every resolution (the Morris Laplacian's lattice sum 0.956 there, 0.984 at 3 dx).
    # 2.5 % and 2 % hold the measured level and fail the narrower kernel's error.
    case, recs, s = run("poiseuille", n_particles=100)
    assert s["profile_error_startup"] < 0.025
    assert s["profile_error_steady"] < 0.02
    assert 0.98 < s["u_centre_ratio"] < 1.02


def test_taylor_green_early_decay():
    # 50 × 50 at Re = 100 over t ≤ 0.05 L/U: the kinetic-energy decay rate within 1.56 % of
    # 16π²/Re, velocity L1 error 0.45 % (measured 2026-12-22 with wcsph's default, the corrected
    # divergence and no artificial term at this viscosity; with the standard divergence and the
    # whole term 4.5 % and 1.03 %, at h = 2.5 dx 2.4 % and 1.1 %). This is the Morris viscosity in
    # a periodic flow; the full run to t = 1 is make accuracy's (0.86 %, docs/accuracy.md). 2 % and
    # 0.6 % hold the measured level and fail the standard pair's.
    case, recs, s = run("taylor_green", duration=0.05, output_every=0.01)
    assert s["ke_decay_rate_error"] < 0.02
    assert s["velocity_l1_error_max"] < 0.006


def test_martin_moyce_small():
    # 312 particles to T = 3.2: the front runs ahead of the data by 8.83 % on average and 11.34 % at
    # most over the 4 data points with T ≤ 3 (measured 2026-12-22, the corrected divergence by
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
    # impact, one output long) 2.95 %, every particle's error 3.2 % at most (measured 2026-12-22
    # with wcsph's defaults, the corrected divergence, no shift within a support of the surface;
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
    # 5,000 particles: measured 13.6 % mean (max 17.0 %) over T ≤ 3 at wcsph's h = 3 dx (13.3 % and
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
    # wcsph takes its hydrostatic part out (the default): 0.335 % at 8, 0.322 % at 16, drift +0.026 %
    # and +0.010 % per √(L/g) (2026-12-22, no shift within a support of the surface; with the shift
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
    s = run("hydrostatic", n_particles=400, model_changes=dict(delta_hydrostatic=False))[2]
    assert s["hydrostatic_drift"] < -0.004, s["hydrostatic_drift"]


@pytest.mark.validation
def test_hydrostatic_1600():
    # 40 × 40 to 8 √(L/g) against the model's own column at rest: measured 0.256 % at wcsph's
    # h = 3 dx (issue 15's target 0.5 %), 0.21 % against ρ0 g (H − y), drift +0.017 % per √(L/g)
    # (2026-12-22, no shift within a support of the surface: with the shift there 0.536 %, the
    # probe a support under the surface high, and 0.29 %); at 2.5 dx 2.00 % (the gradient's lattice
    # sum 0.967 there, 0.997 at 3 dx). 0.4 % and 0.3 % hold it and fail the shift under the
    # surface; 0.2 % per √(L/g) fails the published δ-SPH's drift (−0.52 %, its error 3.2 %).
    case, recs, s = run("hydrostatic", n_particles=1600)
    assert s["hydrostatic_error_max"] < 0.004
    assert s["hydrostatic_error_incompressible_max"] < 0.003
    assert abs(s["hydrostatic_drift"]) < 0.002


@pytest.mark.validation
def test_poiseuille_400():
    # 20 across at wcsph's h = 3 dx (Wendland's Morris lattice sum 0.984): measured 1.17 % steady,
    # 0.49 % in start-up (1.08 % and 0.44 % with the standard divergence and the whole artificial
    # term); the 1 % target missed by a hair. 1.5 % and 1 % hold it; h = 2.5 dx
    # (4.1 %, wcsph's until the change) fails it.
    case, recs, s = run("poiseuille")
    assert s["profile_error_steady"] < 0.015
    assert s["profile_error_startup"] < 0.01


@pytest.mark.validation
def test_taylor_green_10000_early_decay():
    # 100 × 100 over t ≤ 0.05 L/U: measured 0.94 %, velocity L1 0.21 % (1.6 % with the standard
    # divergence). 1.2 % holds it and fails the standard's.
    case, recs, s = run("taylor_green", n_particles=10000, duration=0.05, output_every=0.01)
    assert s["ke_decay_rate_error"] < 0.012
