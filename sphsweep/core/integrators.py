"""Time integrators: the report's position scheme, symplectic Euler, kick-drift-kick leapfrog and
Störmer–Verlet (wcsph's default).

`INTEGRATORS` maps each name to a factory: given a compiled right-hand side `rhs` (rhs.make_rhs), it
returns the compiled step

    step(pa, g, cell_start, order, cell_of, prm, table, t, dt) -> (n_grid, wall catches)

that advances the fluid state `pa` (state.ParticleArrays) from t to t + dt (s), emits what the
emitter table says is due, and leaves a, drho consistent with the new state (the right-hand side
is evaluated once per step; the last evaluation is reused by the next step).

paper (the report's Algorithm 1; Müller et al. 2003 / Pelfrey's tutorial loop):
    X_prev = X;  X += dt V + dt²/2 g;  walls;  grid, ρ, p, a = (pressure + viscosity)/ρ at X;
    X += dt² a;  V = (X − X_prev)/dt;  walls clamp and damp, speed cap.
symplectic_euler:  V += dt a(X, V);  X += dt V  (ρ kicked with V: the defect of leapfrog below).
leapfrog (kick–drift–kick, velocity Verlet):  V += dt/2 a;  X += dt V;  a = a(X, V);  V += dt/2 a.
With the continuity form, ρ is integrated beside V (ρ += dt/2 dρ/dt at each kick).
verlet (Störmer–Verlet with ρ a coordinate, as X is; the continuity form only):
    V += dt/2 a;  X += dt V;  ρ += dt dρ/dt(X − dt/2 V, V);  a = a(X, V, ρ);  V += dt/2 a.

Why `verlet`: kicking ρ beside V, as `leapfrog` does, evaluates the pressure of the new positions
with a density half a step old, which makes the acoustic pair (V, ρ) forward Euler: every
oscillation gains energy in proportion to dt, and only δ-SPH and the artificial viscosity hold it
in the bulk. A lone spray particle hitting a wall has neither, and bounced back 7–36 % faster
than it came (dam tank, 2,000 particles, c0_factor 5–10, 2–10 m/s, safety 1; about half that at
safety 0.5, measured); bounce after bounce, that was the runaway spray of the stability map. `verlet`
updates ρ from the half-step velocities at the step's midpoint before the pressure is computed,
which is the Störmer–Verlet scheme for the pair: neutral in the linear analysis up to ω dt = 2
(sphsweep/analysis/stability_theory.py), and the same bounces come back 0.6–5 % slower (AV, and the pressure
clamp for a particle that arrives thinned), never faster (tests/unit/test_verlet.py). It costs a
second neighbour pass for the density rate (passes.pair_pass without accelerations), lighter than
the force pass.
"""

import math

import numba

from .boundary import backstop_one, clamp_damp, wall_backstop, wrap_periodic
from .emitters import emit
from .jit import jit, pjit
from .params import BOUNDARIES, DENSITY_FORMS
from .rhs import gravity_at
from .state import FLUID
from .terms.shifting import CAP as SHIFT_CAP

CONTINUITY = DENSITY_FORMS["continuity"]
WALL_PARTICLES = BOUNDARIES["wall_particles"]
CLAMP_DAMP = BOUNDARIES["clamp_damp"]


@pjit
def _kick_arrays(v, a, rho, drho, kind, active, dt, cont):
    # Plain arrays, not the ParticleArrays tuple: numba 0.68's parfor silently dropped the ρ
    # update when it took them from the tuple inside this loop (v was updated; measured, and
    # tests/unit/test_integrators.py holds the kick to numpy).
    for i in numba.prange(v.shape[0]):
        if active[i] and kind[i] == FLUID:
            v[i, 0] += dt * a[i, 0]
            v[i, 1] += dt * a[i, 1]
            if cont:
                rho[i] += dt * drho[i]


@jit
def kick(pa, dt, prm):
    """V += dt a (and ρ += dt dρ/dt in the continuity form) for active fluid."""
    # ρ is not floored at ρ0 under the pressure clamp, although spray thins to −50 %: a floor resets
    # each particle's compression history, so pairs that separate and meet again repel earlier than
    # they attracted, and a block dropped on the floor gained 57 % energy on impact (measured).
    # δ-SPH diffuses the deficit away once the spray rejoins the bulk.
    _kick_arrays(pa.v, pa.a, pa.rho, pa.drho, pa.kind, pa.active, dt,
                 prm.density_form == CONTINUITY)


@pjit
def _drift_arrays(x, v, kind, active, dt):
    for i in numba.prange(x.shape[0]):
        if active[i] and kind[i] == FLUID:
            x[i, 0] += dt * v[i, 0]
            x[i, 1] += dt * v[i, 1]


@jit
def drift(pa, dt, prm):
    """X += dt V for active fluid, wrapped on periodic axes."""
    _drift_arrays(pa.x, pa.v, pa.kind, pa.active, dt)
    if prm.periodic_x or prm.periodic_y:
        wrap_periodic(pa.x, pa.kind, pa.active, prm)


@pjit
def _kick_drift_backstop(x, v, a, rho, drho, kind, active, dt_kick, dt, rho_too, prm):
    """V += dt_kick a (and ρ += dt_kick dρ/dt if rho_too), X += dt V and the walls' backstop
    (boundary.wall_backstop) for the active fluid, in one pass; returns the backstop's catches.

    The three per-particle updates of a verlet or leapfrog step's first half, fused: one parallel
    loop instead of three, each of which cost a thread wake-up and a pass over the arrays (the
    same arithmetic in the same order as `kick`, `drift` and `backstop`: a leapfrog dam run of
    300 particles to 0.3 s ends bit-identical).
    """
    walls = prm.boundary == WALL_PARTICLES
    caught = 0
    for i in numba.prange(x.shape[0]):
        if not active[i] or kind[i] != FLUID:
            continue
        v[i, 0] += dt_kick * a[i, 0]
        v[i, 1] += dt_kick * a[i, 1]
        if rho_too:
            rho[i] += dt_kick * drho[i]
        x[i, 0] += dt * v[i, 0]
        x[i, 1] += dt * v[i, 1]
        if walls:
            caught += backstop_one(x, v, i, prm)
    return caught


@jit
def kick_drift(pa, dt_kick, dt, prm, rho_too):
    """`kick` by dt_kick (ρ too if rho_too), `drift` by dt and `backstop` as one pass
    (`_kick_drift_backstop`); returns the backstop's catches."""
    caught = _kick_drift_backstop(pa.x, pa.v, pa.a, pa.rho, pa.drho, pa.kind, pa.active, dt_kick,
                                  dt, rho_too, prm)
    if prm.periodic_x or prm.periodic_y:
        # Along a periodic axis only, where the backstop does nothing: the order does not matter.
        wrap_periodic(pa.x, pa.kind, pa.active, prm)
    return caught


@jit
def _max_speed(v, kind, active):
    s2 = 0.0
    for i in range(v.shape[0]):
        if active[i] and kind[i] == FLUID:
            s2 = max(s2, v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1])
    return math.sqrt(s2)


@pjit
def _shift_arrays(x, v, grad_c, grad_v, kind, active, coef, cap):
    for i in numba.prange(x.shape[0]):
        if active[i] and kind[i] == FLUID:
            sx = -coef * grad_c[i, 0]
            sy = -coef * grad_c[i, 1]
            s = math.sqrt(sx * sx + sy * sy)
            if s > cap:
                sx *= cap / s
                sy *= cap / s
            x[i, 0] += sx
            x[i, 1] += sy
            # The velocity field at the new position, to first order (Lind et al. 2012): a shift
            # moves the particle, not the flow.
            v[i, 0] += sx * grad_v[i, 0] + sy * grad_v[i, 1]
            v[i, 1] += sx * grad_v[i, 2] + sy * grad_v[i, 3]


@jit
def shift(pa, prm, dt):
    """Particle shifting after a step (terms/shifting.py): δr = −A ĥ |v|max dt ∇C, at most 0.1 dx,
    x += δr and v += δr·∇v for the active fluid; wrapped on periodic axes, and the walls' backstop after it. Returns the
    backstop's catches; nothing is done when prm.shifting is 0."""
    if prm.shifting <= 0.0:
        return 0
    coef = prm.shifting * 0.5 * prm.h * _max_speed(pa.v, pa.kind, pa.active) * dt
    _shift_arrays(pa.x, pa.v, pa.grad_c, pa.grad_v, pa.kind, pa.active, coef, SHIFT_CAP * prm.dx)
    if prm.periodic_x or prm.periodic_y:
        wrap_periodic(pa.x, pa.kind, pa.active, prm)
    return backstop(pa, prm)


@jit
def backstop(pa, prm):
    """The wall particles' backstop after a drift (boundary.wall_backstop); returns the catches."""
    if prm.boundary == WALL_PARTICLES:
        return wall_backstop(pa.x, pa.v, pa.kind, pa.active, prm)
    return 0


def leapfrog(rhs):
    """Kick–drift–kick (velocity Verlet), ρ kicked beside V in the continuity form."""

    @jit
    def step(pa, g, cs, order, cell_of, prm, table, t, dt):
        caught = kick_drift(pa, 0.5 * dt, dt, prm, prm.density_form == CONTINUITY)
        if table.shape[0] > 0:
            emit(pa, table, t + dt, prm)
        gx, gy = gravity_at(prm, t + dt)
        n_grid = rhs(pa, g, cs, order, cell_of, prm, gx, gy, True, 0.0)
        kick(pa, 0.5 * dt, prm)
        if prm.boundary == CLAMP_DAMP:
            clamp_damp(pa.x, pa.v, pa.kind, pa.active, prm)
        caught += shift(pa, prm, dt)
        return n_grid, caught

    return step


def symplectic_euler(rhs):
    """V += dt a(X, V);  X += dt V."""

    @jit
    def step(pa, g, cs, order, cell_of, prm, table, t, dt):
        kick(pa, dt, prm)
        drift(pa, dt, prm)
        caught = backstop(pa, prm)
        if prm.boundary == CLAMP_DAMP:
            clamp_damp(pa.x, pa.v, pa.kind, pa.active, prm)
        if table.shape[0] > 0:
            emit(pa, table, t + dt, prm)
        gx, gy = gravity_at(prm, t + dt)
        n_grid = rhs(pa, g, cs, order, cell_of, prm, gx, gy, True, 0.0)
        caught += shift(pa, prm, dt)
        return n_grid, caught

    return step


def paper(rhs):
    """The report's Algorithm 1 (returns 0 wall catches).

    The report accumulates forces but never says how they move particles; as in the Clavet-style
    loop it follows, they act as a displacement dt² a at the predicted positions (the smallest
    reading that makes the printed loop a consistent second-order update).
    """

    @jit
    def step(pa, g, cs, order, cell_of, prm, table, t, dt):
        x, v, a, xp, kind, active = pa.x, pa.v, pa.a, pa.x_prev, pa.kind, pa.active
        n = x.shape[0]
        half_dt2 = 0.5 * dt * dt
        gx, gy = gravity_at(prm, t)
        # Emit first: a particle activated after X_prev is saved would take its parked position as
        # X_prev and leave with V = (X − X_prev)/dt of hundreds (tests/unit/test_solver.py).
        if table.shape[0] > 0:
            emit(pa, table, t, prm)
        for i in range(n):
            if active[i] and kind[i] == FLUID:
                xp[i, 0] = x[i, 0]
                xp[i, 1] = x[i, 1]
                x[i, 0] += dt * v[i, 0] + half_dt2 * gx
                x[i, 1] += dt * v[i, 1] + half_dt2 * gy
        if prm.periodic_x or prm.periodic_y:
            wrap_periodic(x, kind, active, prm)
        if prm.boundary == CLAMP_DAMP:
            clamp_damp(x, v, kind, active, prm)
        n_grid = rhs(pa, g, cs, order, cell_of, prm, gx, gy, False, 0.0)
        dt2 = dt * dt
        lx = prm.xmax - prm.xmin
        ly = prm.ymax - prm.ymin
        for i in range(n):
            if active[i] and kind[i] == FLUID:
                x[i, 0] += dt2 * a[i, 0]
                x[i, 1] += dt2 * a[i, 1]
                ddx = x[i, 0] - xp[i, 0]
                ddy = x[i, 1] - xp[i, 1]
                # A particle that wrapped across a periodic edge moved by the short way round.
                if prm.periodic_x:
                    ddx -= lx * round(ddx / lx)
                if prm.periodic_y:
                    ddy -= ly * round(ddy / ly)
                v[i, 0] = ddx / dt
                v[i, 1] = ddy / dt
                a[i, 0] += gx
                a[i, 1] += gy
        if prm.periodic_x or prm.periodic_y:
            wrap_periodic(x, kind, active, prm)
        if prm.boundary == CLAMP_DAMP:
            clamp_damp(x, v, kind, active, prm)
        return n_grid, 0

    return step


def verlet(rhs):
    """Störmer–Verlet with ρ a coordinate (see the module notes); needs the continuity form
    (models.params checks) and a right-hand side with the split rate (rhs.Switches.split_rate)."""

    @jit
    def step(pa, g, cs, order, cell_of, prm, table, t, dt):
        caught = kick_drift(pa, 0.5 * dt, dt, prm, False)
        if table.shape[0] > 0:
            emit(pa, table, t + dt, prm)
        gx, gy = gravity_at(prm, t + dt)
        n_grid = rhs(pa, g, cs, order, cell_of, prm, gx, gy, True, dt)
        _kick_arrays(pa.v, pa.a, pa.rho, pa.drho, pa.kind, pa.active, 0.5 * dt, False)
        if prm.boundary == CLAMP_DAMP:
            clamp_damp(pa.x, pa.v, pa.kind, pa.active, prm)
        caught += shift(pa, prm, dt)
        return n_grid, caught

    return step


# By name: the names of params.INTEGRATORS (tests/unit/test_integrators.py runs over all of them).
INTEGRATORS = {"paper": paper, "symplectic_euler": symplectic_euler, "leapfrog": leapfrog,
               "verlet": verlet}
