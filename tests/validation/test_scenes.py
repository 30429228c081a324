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
    # (averaged over the last quarter) against the model's own column at rest within 3 % of
    # ρ0 g H (measured 2.35 %, mean 1.61 %; 2.28 % against ρ0 g (H − y); the ladder's 20 × 20 and
    # 40 × 40 at 8 √(L/g): 2.02 % and 2.00 %, the standard gradient's lattice error). 3 % fails a
    # gradient normalisation as poor as spiky's (5–8 %). It does not fail a lost wall correction
    # (Adami's hydrostatic term dropped from the wall pressure: 3.0 %, measured before
    # model.delta_hydrostatic): the fluid's pressure is set by the weight above it, whatever holds
    # it up; test_solver.py::test_column_at_rest_stays_at_rest and tests/regression catch that one.
    case, recs, s = run("hydrostatic", n_particles=100, ramp=0.5, duration=4.0)
    assert s["hydrostatic_error_max"] < 0.03
    assert s["hydrostatic_error_mean"] < 0.02
    # The pressure grows with depth: the probes read a monotone profile.
    p = recs[-1]["pressure_probe"]
    assert np.all(np.diff(p) > 0)


def test_poiseuille_small():
    # 10 across, to t = L²/ν. The start-up profiles within 1.3 % of u_max (measured), the steady one
    # within 3.1 % (measured; 4.1–4.3 % at 20 and 40 across: the Morris operator's lattice sum at
    # h = 2.5 dx is 0.956, so the steady profile is ~4 % too fast at every resolution).
    case, recs, s = run("poiseuille", n_particles=100)
    assert s["profile_error_startup"] < 0.025
    assert s["profile_error_steady"] < 0.05
    # Too fast, not too slow: the sign of the known deficit.
    assert 1.0 < s["u_centre_ratio"] < 1.05


def test_taylor_green_early_decay():
    # 50 × 50 at Re = 100 over t ≤ 0.05 L/U, before the Lagrangian lattice is sheared at the
    # vortices' stagnation points: the kinetic-energy decay rate within 2.4 % of 16π²/Re, velocity
    # L1 error 1.1 % (measured with `verlet`; 1.5 % and 1.3 % with `leapfrog`; 5.5 % at 25 × 25).
    # This is the Morris viscosity in a periodic flow; the full run to t = 1 misses the target
    # (docs/accuracy.md).
    case, recs, s = run("taylor_green", duration=0.05, output_every=0.01)
    assert s["ke_decay_rate_error"] < 0.03
    assert s["velocity_l1_error_max"] < 0.02


def test_martin_moyce_small():
    # 288 particles to T = 3.2: the front runs ahead of the data by 10.0 % on average and 12.0 % at
    # most over the 4 data points with T ≤ 3 (measured without the pressure clamp; 10.9 % and 13.4 %
    # with it, at 80c435c; 13–14 % at 1,250 and 5,000),
    # below Ritter's shallow-water bound 1 + 2T. The run is deterministic (the same cached machine
    # code, the same result on 1 or 2 threads), so the margin is not for noise: 11.5 % and 13.5 %
    # hold the measured level and fail a change that moves the front by more than ~1.5 % of its
    # position (0.06 a at T = 3) further from the data. Times are T = t √(2g/a) with the
    # model's own g, so this test cannot see g itself (tests/unit/test_si_references.py does).
    case, recs, s = run("martin_moyce", n_particles=312, duration=3.2)
    assert s["front_error_points"] >= 4
    assert s["front_error_mean"] < 0.115
    assert s["front_error_max"] < 0.135
    T = np.array([r["t_nondim"] for r in recs])
    z = np.array([r["front_z_over_a"] for r in recs])
    late = T > 0.5
    assert np.all(z[late] < 1 + 2 * T[late])


def test_fig1_stream_bulk_density():
    # A Fig. 1 case: single_stream, 500 particles, μ = 0.25 Pa·s, to 8 √(L/g). The 99th
    # percentile of |ρ − ρ0|/ρ0 over the bulk: its median over the outputs 0.37 %, its peak (an
    # impact, one output long) 3.11 %, every particle's error 3.7 % at most (measured with wcsph's
    # defaults, `make fig1` at df83e2a; with δ-SPH as published 0.34 %, 2.50 %, 4.4 %;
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
    # 5,000 particles: measured 13.9 % mean (max 17.4 %) over T ≤ 3, the front ahead of the data
    # (no gate-release lag modelled; 15.5 % and 19 % with the pressure clamp). 15.5 % and 19 % hold
    # the new level within ~1.5 points.
    case, recs, s = run("martin_moyce", n_particles=5000)
    assert s["front_error_mean"] < 0.155
    assert s["front_error_max"] < 0.19


def test_a_tank_at_rest_stays_at_its_pressure():
    # 20 × 20 for 8 and 16 √(L/g). Molteni & Colagrossi's δ-SPH alone (delta_hydrostatic=false)
    # lowers the floor's pressure without end: hydrostatic_error_max 0.57 % at 4, 3.5 % at 8,
    # 7.7 % at 16 √(L/g), drift −0.75 % of ρ0 g H per √(L/g) at 8 (measured; docs/accuracy.md
    # "δ-SPH and the tank at rest"). wcsph takes its hydrostatic part out (the default): 2.02 % at
    # 8, 2.55 % at 16, drift +0.13 % and +0.14 % per √(L/g) (the standard gradient's own error,
    # steady). 1 point between the two fails the published term's drift four times over; 0.4 %
    # per √(L/g) fails its drift measure, about half of it.
    errors, drifts = [], []
    for d in (8.0, 16.0):
        s = run("hydrostatic", n_particles=400, duration=d)[2]
        errors.append(s["hydrostatic_error_max"])
        drifts.append(s["hydrostatic_drift"])
    assert abs(errors[1] - errors[0]) < 0.01, errors
    assert max(errors) < 0.03, errors
    assert max(abs(d) for d in drifts) < 0.004, drifts
    # The measure sees the published term's drift (a transient could pass the error alone).
    s = run("hydrostatic", n_particles=400, model_changes=dict(delta_hydrostatic=False))[2]
    assert s["hydrostatic_drift"] < -0.004, s["hydrostatic_drift"]


@pytest.mark.validation
def test_hydrostatic_1600():
    # 40 × 40 to 8 √(L/g) against the model's own column at rest: measured 2.00 % (target 1 %;
    # issue 15's 0.5 %: the standard gradient's lattice sum, 0.967 at h = 2.5 dx, leaves the
    # pressure 0.3 % (top) to 2.0 % (floor) above the column; docs/accuracy.md), 1.96 % against
    # ρ0 g (H − y), drift +0.05 % per √(L/g). 2.2 % holds it; 0.2 % per √(L/g) fails the published
    # δ-SPH's drift (−0.43 %).
    case, recs, s = run("hydrostatic", n_particles=1600)
    assert s["hydrostatic_error_max"] < 0.022
    assert s["hydrostatic_error_incompressible_max"] < 0.022
    assert abs(s["hydrostatic_drift"]) < 0.002


@pytest.mark.validation
def test_poiseuille_target_met_at_h_3dx():
    # The 1 % target is met with h = 3 dx (Wendland's Morris lattice sum 0.985): measured 1.09 %
    # at 20 across; 1.5 % holds it. At the default h = 2.5 dx it is 4.1 % (test above).
    case, recs, s = run("poiseuille", model_changes={"h_over_dx": 3.0})
    assert s["profile_error_steady"] < 0.015
    assert s["profile_error_startup"] < 0.01


@pytest.mark.validation
def test_taylor_green_10000_early_decay():
    case, recs, s = run("taylor_green", n_particles=10000, duration=0.05, output_every=0.01)
    assert s["ke_decay_rate_error"] < 0.02
