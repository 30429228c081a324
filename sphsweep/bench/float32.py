"""Would float32 pay in the pair passes? A proxy of the rate pass in float64 and float32.

    python -m sphsweep.bench.float32 [--n 10000] [--threads 1 2] [--repeats 7] [--out FILE.jsonl]

Issue 16 lists float32 storage among the levers for a cheaper step. The core is float64 only, and
a float32 core (state, scratch, every term and constant typed) is a rewrite that needs its own
accuracy ladders; this measures first what it could gain. One pair loop shaped like the rate
pass's bulk work (the kernel gradient, the moment M_i, the corrected divergence's velocity-gradient
sums, δ-SPH's difference, the Shepard sum) walks the neighbours of the wcsph dam at --n fluid
particles after 300 steps as the core does: the particles in the grid's cell order, each fluid
particle's three stencil rows (neighbours.stencil_range), a view of each range looped from 0
(passes.py). It is compiled under the core's fastmath policy in float64 and in float32 (every
array and constant float32); both vectorise (packed square roots, 512-bit registers on this
machine). The ranges are padded as the core pads them (to whole vectors of 4, never past the end of
a grid row: neighbours.stencil_range), and also to 8 for float64 and to 16 for float32 (their
lanes in a 512-bit register), since a float32 core would pad to its own width. Prints, and appends
to --out as JSON lines, per thread count and variant the best over --repeats of 50 calls (ms, the
variants alternating), the candidates per fluid particle, the ratio of the core's float64 time to
this variant's (above 1: faster) and the largest difference of the results relative to the largest
float64 result. The loop is a proxy, not the pass: it bounds what the lever could gain here.
"""

import argparse
import json
import math
import time
from pathlib import Path

import numba
import numpy as np

from ..core.jit import FASTMATH
from ..core.neighbours import cell_coords, stencil_range
from ..core.state import FLUID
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
                # Views of the range, indexed from 0, as the core's passes loop (passes.py).
                s, e = starts[i, row], ends[i, row]
                xs_, ys_, vx_, vy_, rh_, vo_, fl_ = xs[s:e], ys[s:e], vx[s:e], vy[s:e], rh[s:e], vo[s:e], fl[s:e]
                for k in range(e - s):
                    dx = xi - xs_[k]
                    dy = yi - ys_[k]
                    r2 = dx * dx + dy * dy
                    inside = one if (r2 < h2 and r2 > zero) else zero
                    r = math.sqrt(r2 if r2 > zero else h2)
                    q = one - r * ih
                    q = q if q > zero else zero
                    g = vo_[k] * inside * cg * q * q * q
                    mxx += g * dx * dx
                    mxy += g * dx * dy
                    myy += g * dy * dy
                    ux = vxi - vx_[k]
                    uy = vyi - vy_[k]
                    cxx -= g * dx * ux
                    cxy -= g * dy * ux
                    cyx -= g * dx * uy
                    cyy -= g * dy * uy
                    dif += fl_[k] * g * (-two * (rh_[k] - ri))
                    shep += vo_[k] * inside * q * q * q * q * (one + four * r * ih)
            det = mxx * myy - mxy * mxy
            idet = one / det if det > tiny else zero
            out[i] = ri * (-(cxx * myy - cxy * mxy - cyx * mxy + cyy * mxx) * idet) + tenth * dif + shep

    return loop


def layout(n: int):
    """The dam at n fluid particles after 300 steps as the core's pair passes see it: the particles
    in the grid's cell order, the fluid's positions in it, and each fluid particle's three stencil
    rows as the core walks them (neighbours.stencil_range, unpadded: (start, end, end of its grid
    row), so that a range can be padded to any number of lanes)."""
    case, s = build("wcsph", n, 0.25)
    s.advance_to(float("inf"), max_steps=300)
    st, g = s.state, s.grid
    order = g.order[:g.n_grid]
    x, v, rho, m, kind = st.x[order], st.v[order], st.rho[order], st.mass[order], st.kind[order]
    fluid = np.flatnonzero(kind == FLUID)
    rows = np.empty((len(fluid), 3, 3), np.int64)
    for q, k in enumerate(fluid):
        cx, cy = cell_coords(g.cell_of[order[k]], g.spec)
        for r, row in enumerate((-1, 0, 1)):
            s0, e0 = stencil_range(g.cell_start, g.spec, cx, cy, row, 0, False)
            ry = min(max(cy + row, 0), g.spec.ncy - 1)
            rows[q, r] = s0, e0, g.cell_start[(ry + 1) * g.spec.ncx]
    return x, v, rho, m, kind, fluid, rows, s.prm.h


def padded(rows, lanes: int):
    """The rows' ranges with each end rounded up to a whole number of `lanes` past its start, never
    past the end of its grid row (neighbours.stencil_range's padding, which the core does for 4)."""
    s0, e0, row_end = rows[..., 0], rows[..., 1], rows[..., 2]
    e = np.where(e0 > s0, np.minimum(s0 + -(-(e0 - s0) // lanes) * lanes, row_end), e0)
    return s0.copy(), e


def measure(n: int, threads: list[int], repeats: int) -> list[dict]:
    x, v, rho, m, kind, fluid, rows, h = layout(n)
    # (name, float type, lanes the ranges are padded to): the core's float64 padding of 4, and
    # float32 both so and to its own 16 lanes (a 512-bit register), as a float32 core would pad.
    variants = (("float64", np.float64, 4), ("float64_pad8", np.float64, 8), ("float32", np.float32, 4),
                ("float32_pad16", np.float32, 16))
    calls = {}
    for name, f, lanes in variants:
        cols = [c.astype(f) for c in (x[:, 0], x[:, 1], v[:, 0], v[:, 1], rho, m / rho, kind == FLUID)]
        own = [c[fluid].copy() for c in cols[:5]]
        out = np.zeros(len(fluid), f)
        starts, ends = padded(rows, lanes)
        loop = make_loop(f)
        args = (*own, *cols, starts, ends, f(h), f(1.0), out)
        loop(*args)  # compile
        calls[name] = (loop, args, float((ends - starts).sum() / len(fluid)))
    result = []
    for t in threads:
        numba.set_num_threads(t)
        best = {name: math.inf for name in calls}
        for _ in range(repeats):
            for name, (loop, args, _) in calls.items():
                t0 = time.perf_counter()
                for _ in range(50):
                    loop(*args)
                best[name] = min(best[name], (time.perf_counter() - t0) / 50)
        o64 = calls["float64"][1][-1]
        row = dict(n_fluid=int(len(fluid)), threads=t)
        for name in calls:
            o = calls[name][1][-1].astype(np.float64)
            row[name] = dict(ms=best[name] * 1e3, candidates_per_particle=calls[name][2],
                             ratio_float64_over_this=best["float64"] / best[name],
                             max_relative_difference=float(np.abs(o64 - o).max() / np.abs(o64).max()))
        result.append(row)
    return result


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
