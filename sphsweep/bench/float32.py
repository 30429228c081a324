"""Would float32 pay in the pair passes? A proxy of the rate pass in float64 and float32.

    python -m sphsweep.bench.float32 [--n 10000] [--threads 1 2] [--repeats 7] [--out FILE.jsonl]

Issue 16 lists float32 storage among the levers for a cheaper step. The core is float64 only, and
a float32 core (state, scratch, every term and constant typed) is a rewrite that needs its own
accuracy ladders; this measures first what it could gain. One pair loop shaped like the rate
pass's bulk work (the kernel gradient, the moment M_i, the corrected divergence's velocity-gradient
sums, δ-SPH's difference, the Shepard sum) walks the contiguous neighbour ranges (three cell rows
per particle, particles sorted by cell) of the wcsph dam at --n fluid particles after 300 steps,
compiled twice under the core's fastmath policy: in float64, and in float32 with every array and
constant float32. Both vectorise (packed square roots; 512-bit registers on this machine). Prints,
and appends to --out as JSON lines, per thread count the best over --repeats of 50 calls of each
(ms, alternating) and their ratio float64 / float32 (above 1: float32 faster), with the largest
difference of the two results relative to the largest result. The loop is a proxy, not the pass:
a ratio at or below 1 says the lever cannot pay here, whatever the rest of a float32 core costs.
"""

import argparse
import json
import math
import time
from pathlib import Path

import numba
import numpy as np

from ..core.jit import FASTMATH
from .speed import build


def make_loop(f):
    """The proxy loop compiled for float type f (np.float64 or np.float32), constants of type f."""
    one, two, zero, four, tenth, tiny = f(1.0), f(2.0), f(0.0), f(4.0), f(0.1), f(1e-12)

    @numba.njit(parallel=True, fastmath=set(FASTMATH), error_model="numpy")
    def loop(xo, yo, vxo, vyo, ro, xs, ys, vx, vy, rh, vo, fl, starts, ends, h, cg, out):
        h2 = h * h
        ih = one / h
        for i in numba.prange(out.shape[0]):
            xi, yi, vxi, vyi, ri = xo[i], yo[i], vxo[i], vyo[i], ro[i]
            mxx = mxy = myy = cxx = cxy = cyx = cyy = dif = shep = zero
            for row in range(3):
                for k in range(starts[i, row], ends[i, row]):
                    dx = xi - xs[k]
                    dy = yi - ys[k]
                    r2 = dx * dx + dy * dy
                    inside = one if (r2 < h2 and r2 > zero) else zero
                    r = math.sqrt(r2 if r2 > zero else h2)
                    q = one - r * ih
                    q = q if q > zero else zero
                    g = vo[k] * inside * cg * q * q * q
                    mxx += g * dx * dx
                    mxy += g * dx * dy
                    myy += g * dy * dy
                    ux = vxi - vx[k]
                    uy = vyi - vy[k]
                    cxx -= g * dx * ux
                    cxy -= g * dy * ux
                    cyx -= g * dx * uy
                    cyy -= g * dy * uy
                    dif += fl[k] * g * (-two * (rh[k] - ri))
                    shep += vo[k] * inside * q * q * q * q * (one + four * r * ih)
            det = mxx * myy - mxy * mxy
            idet = one / det if det > tiny else zero
            out[i] = ri * (-(cxx * myy - cxy * mxy - cyx * mxy + cyy * mxx) * idet) + tenth * dif + shep

    return loop


def layout(n: int):
    """The dam at n fluid particles after 300 steps, sorted by cells of size h: the arrays (all
    particles), the fluid's indices, and each fluid particle's three row ranges (start, end)."""
    case, s = build("wcsph", n, 0.25)
    s.advance_to(float("inf"), max_steps=300)
    st = s.state
    a = st.active
    x, v, rho, m, kind = st.x[a], st.v[a], st.rho[a], st.mass[a], st.kind[a]
    h = s.prm.h
    ix = np.floor(x[:, 0] / h).astype(np.int64)
    iy = np.floor(x[:, 1] / h).astype(np.int64)
    ix -= ix.min() - 1
    iy -= iy.min() - 1
    nx = int(ix.max()) + 2
    key = iy * nx + ix
    o = np.argsort(key, kind="stable")
    x, v, rho, m, kind, key, ix, iy = x[o], v[o], rho[o], m[o], kind[o], key[o], ix[o], iy[o]
    cs = np.searchsorted(key, np.arange(int(key.max()) + 2 * nx + 4))
    fluid = np.flatnonzero(kind == 0)
    starts = np.empty((len(fluid), 3), np.int64)
    ends = np.empty((len(fluid), 3), np.int64)
    for r, d in enumerate((-1, 0, 1)):
        c0 = (iy[fluid] + d) * nx + ix[fluid] - 1
        starts[:, r] = cs[c0]
        ends[:, r] = cs[c0 + 3]
    return x, v, rho, m, kind, fluid, starts, ends, h


def measure(n: int, threads: list[int], repeats: int) -> list[dict]:
    x, v, rho, m, kind, fluid, starts, ends, h = layout(n)
    calls = {}
    for f in (np.float64, np.float32):
        cols = [c.astype(f) for c in (x[:, 0], x[:, 1], v[:, 0], v[:, 1], rho, m / rho, kind == 0)]
        own = [c[fluid].copy() for c in cols[:5]]
        out = np.zeros(len(fluid), f)
        loop = make_loop(f)
        args = (*own, *cols, starts, ends, f(h), f(1.0), out)
        loop(*args)  # compile
        calls[f.__name__] = (loop, args)
    rows = []
    for t in threads:
        numba.set_num_threads(t)
        best = {name: math.inf for name in calls}
        for _ in range(repeats):
            for name, (loop, args) in calls.items():
                t0 = time.perf_counter()
                for _ in range(50):
                    loop(*args)
                best[name] = min(best[name], (time.perf_counter() - t0) / 50)
        o64, o32 = calls["float64"][1][-1], calls["float32"][1][-1]
        rows.append(dict(n_fluid=int(len(fluid)), threads=t,
                         candidates_per_particle=float((ends - starts).sum() / len(fluid)),
                         float64_ms=best["float64"] * 1e3, float32_ms=best["float32"] * 1e3,
                         ratio_64_over_32=best["float64"] / best["float32"],
                         max_relative_difference=float(np.abs(o64 - o32.astype(np.float64)).max()
                                                       / np.abs(o64).max())))
    return rows


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10000, help="fluid particles of the dam")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--out", type=Path)
    a = ap.parse_args(argv)
    bad = [t for t in a.threads if not 1 <= t <= numba.config.NUMBA_NUM_THREADS]
    if bad or a.n < 100 or a.repeats < 1:
        ap.error(f"--threads {bad or a.threads} must be 1 to {numba.config.NUMBA_NUM_THREADS}, "
                 f"--n {a.n} at least 100, --repeats {a.repeats} at least 1")
    rows = measure(a.n, a.threads, a.repeats)
    for r in rows:
        print(json.dumps(r))
    if a.out:
        a.out.parent.mkdir(parents=True, exist_ok=True)
        with a.out.open("a") as fh:
            for r in rows:
                fh.write(json.dumps(r) + "\n")


if __name__ == "__main__":
    main()
