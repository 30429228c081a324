"""Long runs (slow): the wcsph dam break settles to rest and stays there for more than 10 collapse
times without its kinetic energy creeping up; the streams keep pooling and no particle escapes.

About 17–20 s each on one core (300 particles, 50–60 √(L/g)).
"""

import math

import numba
import numpy as np
import pytest

from sphsweep.core.models import get_model
from sphsweep.core.solver import Solver
from sphsweep.diagnostics import sample
from sphsweep.scenes import get_scene

pytestmark = pytest.mark.slow

N = 300  # small: the point is the length of the run, not its resolution
# At rest: kinetic energy at most 1e-3 of its peak, i.e. an rms speed ≤ 3 % of that at the peak.
REST = 1e-3


def long_run(scene: str, duration: float) -> dict:
    """Run `scene` (wcsph, μ = 0.25, one thread) for `duration` √(L/g), sampling every 0.1."""
    numba.set_num_threads(1)
    case = get_scene(scene).build(get_model("wcsph"), 0.25, n_particles=N, duration=duration,
                                  output_every=0.1)
    solver = Solver(case.particles, case.domain, case.params, case.emitters)
    W, dx = case.info["tank_width"], case.info["dx"]
    rec = {k: [] for k in ("t", "ke", "n", "front", "excursion")}

    def watch(sv):
        d = sample(sv, case)
        x = sv.state.x[sv.state.fluid]
        rec["t"].append(sv.t / case.info["time_scale"])
        rec["ke"].append(d["kinetic_energy"])
        rec["n"].append(d["n_active"])
        rec["front"].append(d.get("front_position", math.nan))
        # How far a fluid particle is past a wall plane (x = 0, x = W, y = 0), in spacings.
        rec["excursion"].append(max(0.0, -x[:, 0].min(), x[:, 0].max() - W, -x[:, 1].min()) / dx
                                if x.size else 0.0)

    res = solver.run(case.end_time, [watch], every=case.output_every)
    out = {k: np.asarray(v) for k, v in rec.items()}
    out.update(status=res.status, reason=res.reason, case=case, steps=res.steps)
    return out


def settled(r: dict) -> float:
    """The time (√(L/g)) after which kinetic energy stays at rest (≤ REST × its peak)."""
    ke = r["ke"]
    above = np.flatnonzero(ke > REST * ke.max())
    return r["t"][above[-1] + 1] if above[-1] + 1 < ke.size else math.inf


def no_creep(r: dict, start: float) -> None:
    """From `start` on, kinetic energy shows no upward trend: in each of three equal windows its
    maximum is below the previous window's, and a straight line fitted to log KE falls."""
    m = r["t"] >= start
    t, ke = r["t"][m], r["ke"][m]
    windows = np.array_split(np.arange(t.size), 3)
    maxima = [ke[w].max() for w in windows]
    assert maxima[1] < maxima[0] and maxima[2] < maxima[1], maxima
    slope = np.polyfit(t, np.log(ke), 1)[0]
    assert slope < 0, slope


def test_dam_settles_and_stays_at_rest_for_ten_collapse_times():
    r = long_run("dam", 65.0)
    assert r["status"] == "completed", r["reason"]
    # Collapse time: the surge front reaches the far wall (95 % of the tank), ≈ 1.1 √(L/g).
    reached = np.flatnonzero(r["front"] >= 0.95 * r["case"].info["tank_width"])
    t_c = r["t"][reached[0]]
    assert 0.5 < t_c < 2.0, t_c
    # Sloshing dies away in ~35 √(L/g) (μ = 0.25 Pa·s); after that it stays at rest for the rest
    # of the run, which is more than 10 collapse times (measured: settled at 36.2 at wcsph's
    # h = 3 dx, hence a run of 65; 33.2 at h = 2.5 dx, t_c = 1.1, with
    # particle shifting at CFL 0.5; 30.8 at 0.375; 24.3 without shifting, 20 with the pressure clamp p ≥ 0, whose lost tension
    # damped the sloshing; the physical decay, the floor's boundary layer included, is ~4 × slower
    # than the fitted one (docs/stability.md, "Long runs"), so numerical dissipation sets this
    # time, and less of it is no fault).
    t_rest = settled(r)
    assert r["t"][-1] - t_rest >= 10 * t_c, (t_rest, t_c)
    no_creep(r, t_rest)
    # The last third is below the rest threshold and still falling: the last tenth far below it
    # (measured: 3.9e-4 and 2.5e-5 of the peak at h = 3 dx over 65; at 2.5 dx over 50, 8.1e-4
    # and 4.4e-5; 6.1e-4 and 1.9e-5 at CFL 0.375; 5e-5 for the last third without shifting).
    last = r["t"] >= 2 / 3 * r["t"][-1]
    assert r["ke"][last].max() < REST * r["ke"].max()
    tenth = r["t"] >= 0.9 * r["t"][-1]
    assert r["ke"][tenth].max() < 0.1 * REST * r["ke"].max()
    # Nothing leaks: every particle is still in play and none has crossed the first row of wall
    # particles (0.5 dx behind each wall plane; the solver's guard stops a run beyond it).
    assert (r["n"] == r["n"][0]).all()
    assert r["excursion"].max() < 0.5, r["excursion"].max()


@pytest.mark.parametrize("scene", ["single_stream", "multi_stream"])
def test_streams_keep_pooling_and_nothing_escapes(scene):
    # 60 √(L/g): when the sloshing pool falls below REST is chaotic. Measured for multi_stream with
    # the particles re-sorted every 7 / 13 / 20 / 31 steps (round-off apart, the same physics):
    # 44.2 / 39.4 / 46.3 / 41.7 √(L/g) at dabd302, 41.8 / 41.8 / 39.5 / 41.7 at e2dbdc8; at 50 the
    # 10 √(L/g) at rest asked below held for one ordering in four at either commit.
    r = long_run(scene, 60.0)
    assert r["status"] == "completed", r["reason"]
    n = r["n"]
    # Pooling: the active count never drops and every particle is poured (in ~4 √(L/g); the
    # third nozzle of multi_stream opens at 3).
    assert (np.diff(n) >= 0).all()
    assert n[-1] == N
    poured = r["t"][np.flatnonzero(n == N)[0]]
    assert poured < 8.0, poured
    # The splash stays inside the tank: at most a fraction of a spacing into the wall layer
    # (measured: 0.03–0.18 dx at the impacts).
    assert r["excursion"].max() < 0.5, r["excursion"].max()
    # The pool comes to rest (measured: by 28.3 and 37.9 √(L/g) at CFL 0.5, 25.8 and 37.5 at
    # 0.375, 25.5 and 35.4 without shifting, 20–27 with the pressure clamp; multi_stream 39.4–46.3
    # today, above) and stays there, for the last 10 √(L/g) at least, with no creep.
    t_rest = settled(r)
    assert r["t"][-1] - t_rest >= 10.0, t_rest
    no_creep(r, t_rest)
