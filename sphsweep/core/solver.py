"""The solver: steps a `Particles` state in time, watches for divergence, calls observers; no I/O.

`Solver.run(until, observers, every)` advances to `until` (s), stopping exactly on every output time
k · every (so outputs lie on an exact grid) and calling each observer there with the solver. The
stepping loop itself is compiled (`advance`): Python is entered only at output times.

After every step a scan of the fluid checks the guards; the first that fires ends the run with a
status and a reason instead of garbage (codes in params.STATUS_REASONS):
non-finite values, a speed above guard_speed, a compression (ρ − ρ0)/ρ0 above guard_density (thin
jets and spray legitimately lose density under the continuity form; runaway compression is the
sign of a blow-up), a fluid particle
outside the domain (by more than guard_margin), an adaptive step below dt_min, a kinetic energy
above guard_energy × the mechanical energy present at the start or brought in by emitters (a
blow-up too slow for the speed guard).
"""

import functools
import math
import time
from dataclasses import dataclass
from typing import Callable, Iterable, Optional

import numba
import numpy as np

from .emitters import EENERGY, N_COLUMNS
from .integrators import INTEGRATORS
from .jit import ensure_cached, jit, pjit
from .neighbours import Grid, make_grid
from .params import STATUS_REASONS, Params
from .rhs import Switches, gravity_at, make_rhs, switches
from .state import FLUID, Domain, Particles
from .timestep import next_dt


@jit
def energy(pa, prm):
    """(kinetic, potential) energy of the active fluid (J/m); potential measured from (xmin, ymin)."""
    x, v, mass, kind, active = pa.x, pa.v, pa.mass, pa.kind, pa.active
    ke = 0.0
    pe = 0.0
    for i in range(x.shape[0]):
        if active[i] and kind[i] == FLUID:
            ke += 0.5 * mass[i] * (v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1])
            pe -= mass[i] * (prm.gx * (x[i, 0] - prm.xmin) + prm.gy * (x[i, 1] - prm.ymin))
    return ke, pe


SCAN_CHUNK = 4096


@pjit
def scan(pa, prm, budget):
    """(vmax, amax, density error max, status code, n active fluid, compression max) over the
    active fluid (compression: max (ρ − ρ0)/ρ0, for the CFL limit's sound speed).

    budget (J/m): the mechanical energy put in so far, for the energy guard. Threads scan chunks of
    SCAN_CHUNK particles into partial results, combined in chunk order (the sums are reproducible
    for a given particle count, whatever the thread count).
    """
    x, v, a, rho, kind, active = pa.x, pa.v, pa.a, pa.rho, pa.kind, pa.active
    mass = pa.mass
    n = x.shape[0]
    lo_x = prm.xmin - prm.guard_margin
    hi_x = prm.xmax + prm.guard_margin
    lo_y = prm.ymin - prm.guard_margin
    hi_y = prm.ymax + prm.guard_margin
    n_chunks = max(1, (n + SCAN_CHUNK - 1) // SCAN_CHUNK)
    # Per chunk: kinetic energy, max v², max a², max |ρ − ρ0|/ρ0, max compression, non-finite,
    # outside, fluid count.
    part = np.zeros((n_chunks, 8))
    for ch in numba.prange(n_chunks):
        ke = 0.0
        v2 = 0.0
        a2 = 0.0
        derr = 0.0
        comp = 0.0
        bad = 0.0
        out = 0.0
        n_fluid = 0.0
        for i in range(ch * SCAN_CHUNK, min(n, (ch + 1) * SCAN_CHUNK)):
            if not active[i] or kind[i] != FLUID:
                continue
            n_fluid += 1.0
            # The raw values, not v² etc.: LLVM folded isfinite(vx² + vy²) away under fastmath,
            # and a NaN velocity went unseen until it reached the positions a step later.
            if not (np.isfinite(v[i, 0]) and np.isfinite(v[i, 1]) and np.isfinite(a[i, 0])
                    and np.isfinite(a[i, 1]) and np.isfinite(rho[i])
                    and np.isfinite(x[i, 0]) and np.isfinite(x[i, 1])):
                bad = 1.0
                continue
            s = v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1]
            q = a[i, 0] * a[i, 0] + a[i, 1] * a[i, 1]
            e = abs(rho[i] - prm.rho0) / prm.rho0
            ke += 0.5 * mass[i] * s
            v2 = max(v2, s)
            a2 = max(a2, q)
            derr = max(derr, e)
            comp = max(comp, rho[i] / prm.rho0 - 1.0)
            if ((not prm.periodic_x and (x[i, 0] < lo_x or x[i, 0] > hi_x))
                    or (not prm.periodic_y and (x[i, 1] < lo_y or x[i, 1] > hi_y))):
                out = 1.0
        part[ch, 0] = ke
        part[ch, 1] = v2
        part[ch, 2] = a2
        part[ch, 3] = derr
        part[ch, 4] = comp
        part[ch, 5] = bad
        part[ch, 6] = out
        part[ch, 7] = n_fluid
    ke = part[:, 0].sum()
    v2, a2, derr, comp, bad, out = (part[:, 1].max(), part[:, 2].max(), part[:, 3].max(),
                                    part[:, 4].max(), part[:, 5].max(), part[:, 6].max())
    n_fluid = part[:, 7].sum()
    vmax = math.sqrt(v2)
    code = 0
    if bad > 0.0:
        code = 1
    elif vmax > prm.guard_speed:
        code = 2
    elif prm.guard_density > 0.0 and comp > prm.guard_density:
        code = 3
    elif out > 0.0:
        code = 4
    elif prm.guard_energy > 0.0 and budget > 0.0 and ke > prm.guard_energy * budget:
        code = 6
    return vmax, math.sqrt(a2), derr, code, int(n_fluid), comp


@jit
def reorder(pa, order, n_grid):
    """Permute every particle array into cell order (inactive particles last), for cache locality."""
    n = pa.x.shape[0]
    perm = np.empty(n, dtype=np.int64)
    seen = np.zeros(n, dtype=np.bool_)
    for k in range(n_grid):
        perm[k] = order[k]
        seen[order[k]] = True
    m = n_grid
    for i in range(n):
        if not seen[i]:
            perm[m] = i
            m += 1
    for arr in (pa.x, pa.v, pa.a, pa.x_prev, pa.grad_c, pa.grad_rho):
        tmp = arr.copy()
        for k in range(n):
            arr[k, 0] = tmp[perm[k], 0]
            arr[k, 1] = tmp[perm[k], 1]
    tmp4 = pa.grad_v.copy()
    for k in range(n):
        for c in range(4):
            pa.grad_v[k, c] = tmp4[perm[k], c]
    for arr in (pa.rho, pa.drho, pa.p, pa.mass, pa.shepard):
        tmp = arr.copy()
        for k in range(n):
            arr[k] = tmp[perm[k]]
    tmp_kind = pa.kind.copy()
    tmp_active = pa.active.copy()
    tmp_pid = pa.pid.copy()
    tmp_nnb = pa.nnb.copy()
    for k in range(n):
        pa.kind[k] = tmp_kind[perm[k]]
        pa.active[k] = tmp_active[perm[k]]
        pa.pid[k] = tmp_pid[perm[k]]
        pa.nnb[k] = tmp_nnb[perm[k]]


def make_advance(step):
    """The compiled stepping loop around one integrator's compiled `step`:

    advance(pa, g, cs, order, cell_of, prm, table, t, t_end, dt, step, max_steps, n_grid, e0)
        -> (t, dt, step, status, work, n_grid, vmax, derr, caught)

    steps from t towards t_end (s), at most max_steps; work counts fluid particle-steps; caught,
    the wall backstop's catches (boundary.py). The last step is shortened to land on t_end exactly.
    e0 (J/m) is the mechanical energy at the start; emitters add theirs (table column EENERGY).
    """

    @jit
    def advance(pa, g, cs, order, cell_of, prm, table, t, t_end, dt, step_no, max_steps, n_grid, e0):
        status = 0
        work = 0
        caught = 0
        taken = 0
        vmax = 0.0
        derr = 0.0
        while t < t_end and taken < max_steps:
            if prm.reorder_every > 0 and step_no % prm.reorder_every == 0 and step_no > 0:
                reorder(pa, order, n_grid)
            h_step = dt
            remaining = t_end - t
            if h_step >= remaining:
                h_step = remaining
            elif h_step > 0.5 * remaining:
                # Two equal steps rather than one full step and a sliver.
                h_step = 0.5 * remaining
            n_grid, c = step(pa, g, cs, order, cell_of, prm, table, t, h_step)
            caught += c
            t = t_end if h_step == remaining else t + h_step
            step_no += 1
            taken += 1
            budget = e0
            for e in range(table.shape[0]):
                budget += table[e, EENERGY]
            vmax, amax, derr, status, n_fluid, comp = scan(pa, prm, budget)
            work += n_fluid
            if status != 0:
                break
            dt = next_dt(vmax, amax, comp, prm)
            if dt < prm.dt_min:
                status = 5
                break
        return t, dt, step_no, status, work, n_grid, vmax, derr, caught

    return advance


@functools.lru_cache(maxsize=None)
def compiled(sw: Switches):
    """(rhs, advance) compiled for the switch tuple `sw`, built once per process."""
    rhs = make_rhs(sw)
    return rhs, make_advance(INTEGRATORS[sw.integrator](rhs))


@dataclass
class RunResult:
    """How a run ended: status is 'completed', 'diverged' or 'running' (stopped at max_steps)."""

    status: str
    reason: str
    t: float
    steps: int
    wall_s: float
    particle_steps: int
    wall_catches: int = 0  # fluid particles the wall backstop put back (boundary.py)


class Solver:
    """Advances one case. `state` is its `Particles` (arrays are reordered in place by cell)."""

    def __init__(self, particles: Particles, domain: Domain, params: Params,
                 emitters: Optional[np.ndarray] = None, switches_: Optional[Switches] = None):
        """switches_: the compiled variant to run, by default the one `params` asks for
        (rhs.switches); the warm-up (warmup.py) passes another to compile it."""
        self.state = particles
        self.domain = domain
        self.prm = params
        self.emitters = (np.zeros((0, N_COLUMNS)) if emitters is None
                         else np.ascontiguousarray(emitters, dtype=np.float64))
        margin = self._margin(particles, domain, params.h)
        self.grid = Grid(make_grid(domain, params.h, margin), particles.n)
        self.t = 0.0
        self.step_count = 0
        self.status = "running"
        self.reason = ""
        self.t_stop = math.nan
        self.particle_steps = 0
        self.wall_catches = 0
        self.wall_s = 0.0
        self.vmax = 0.0
        self.density_error = 0.0
        self.dt = params.dt
        start = time.perf_counter()
        self.switches = switches_ or switches(params)
        # Load the core from the cache, compiled in a child process if need be (jit.py: why).
        ensure_cached(self.switches)
        self._rhs, self._advance = compiled(self.switches)
        self._prime()
        # Compile (or load from the cache) the stepping loop now, with no step taken, so that
        # wall_s counts stepping only and compile_s the rest (the work-precision benchmark).
        self._advance_call(self.t, 0)
        self.compile_s = time.perf_counter() - start

    @staticmethod
    def _margin(particles: Particles, domain: Domain, h: float) -> float:
        """How far the grid must reach beyond the domain to hold the wall particles (m)."""
        # Non-finite positions are left to the guards (the first scan stops the run), not the grid.
        x = particles.x[np.isfinite(particles.x).all(axis=1)]
        if x.shape[0] == 0:
            return h
        over = max(domain.xmin - x[:, 0].min(), x[:, 0].max() - domain.xmax,
                   domain.ymin - x[:, 1].min(), x[:, 1].max() - domain.ymax, 0.0)
        return float(over) + h

    def _prime(self) -> None:
        """Evaluate forces at t = 0, so the first step and the first output see a consistent state."""
        pa = self.state.arrays()
        gx, gy = gravity_at(self.prm, 0.0)
        n_grid = self._rhs(pa, self.grid.spec, self.grid.cell_start, self.grid.order,
                           self.grid.cell_of, self.prm, gx, gy, True, 0.0)
        self.grid.n_grid = n_grid
        ke, pe = energy(pa, self.prm)
        self.e0 = float(ke + pe)
        vmax, amax, derr, code, _, comp = scan(pa, self.prm, self.e0 if self.e0 > 0 else 0.0)
        self.vmax, self.density_error = vmax, derr
        if code != 0:
            self._stop(code)
        else:
            self.dt = float(next_dt(vmax, amax, comp, self.prm))

    def _stop(self, code: int) -> None:
        self.status = "diverged"
        self.reason = STATUS_REASONS[int(code)]
        self.t_stop = self.t

    @property
    def finished(self) -> bool:
        """True once the run has diverged."""
        return self.status == "diverged"

    def _advance_call(self, t_end: float, max_steps: int):
        return self._advance(self.state.arrays(), self.grid.spec, self.grid.cell_start, self.grid.order,
                       self.grid.cell_of, self.prm, self.emitters, self.t, t_end, self.dt,
                       self.step_count, max_steps, self.grid.n_grid, self.e0)

    def advance_to(self, t_end: float, max_steps: int = 2**62) -> None:
        """Step until t_end (s) or max_steps or divergence."""
        if self.finished or self.t >= t_end:
            return
        start = time.perf_counter()
        out = self._advance_call(float(t_end), int(max_steps))
        self.wall_s += time.perf_counter() - start
        t, dt, step, code, work, n_grid, vmax, derr, caught = out
        self.t, self.dt, self.step_count = float(t), float(dt), int(step)
        self.particle_steps += int(work)
        self.wall_catches += int(caught)
        self.grid.n_grid = int(n_grid)
        self.vmax, self.density_error = float(vmax), float(derr)
        if code != 0:
            self._stop(code)

    def step(self) -> None:
        """Take one step (of the current dt)."""
        self.advance_to(math.inf, max_steps=1)

    def run(self, until: float, observers: Iterable[Callable[["Solver"], None]] = (),
            every: Optional[float] = None) -> RunResult:
        """Run to `until` (s), calling each observer at t = 0 and every `every` seconds (and at a stop).

        Output times are k · every exactly. A diverged run calls the observers once more with its
        last state and returns status 'diverged' with the reason.
        """
        observers = list(observers)
        every = until if not every else every
        if not every > 0:
            raise ValueError(f"every: must be > 0, got {every}")
        k = int(round(self.t / every))
        if self.step_count == 0:
            for obs in observers:
                obs(self)
        n_out = int(math.floor(until / every + 1e-9))
        targets = [j * every for j in range(k + 1, n_out + 1)]
        if not targets or targets[-1] < until - 1e-12 * until:
            targets.append(until)
        for target in targets:
            self.advance_to(target)
            for obs in observers:
                obs(self)
            if self.finished:
                break
        if not self.finished:
            self.status = "completed"
        return RunResult(self.status, self.reason, self.t, self.step_count, self.wall_s,
                         self.particle_steps, self.wall_catches)
