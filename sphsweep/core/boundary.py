"""Walls: the report's clamp-and-damp, and fixed wall particles with extrapolated pressure.

clamp_damp (the report; Müller et al. 2003 §4.5 in spirit): a fluid particle past a wall is put back
on it, and its normal velocity is reversed and scaled by the wall's damp factor (side walls:
wall_damp; floor: floor_damp); a speed above v_max is multiplied by velocity_damp.

wall_particles (Adami, Hu & Adams 2012, "A generalized wall boundary condition for smoothed particle
hydrodynamics", J. Comput. Phys. 231, 7057): layers of fixed particles, at least h thick, fill the
kernel support behind the wall. Each takes the pressure of the fluid around it, corrected for the
hydrostatic head between them (static wall, so the wall acceleration term is gravity alone):

    p_w = (Σ_f p_f W_wf + g · Σ_f ρ_f x_wf W_wf) / Σ_f W_wf,    ρ_w = ρ(p_w) by the inverse EOS,

and, for the viscous term, the ghost velocity v_w = −Σ_f v_f W_wf / Σ_f W_wf (no-slip) or +… (free
slip). Fluid then feels the wall through the ordinary pressure term, which stops it: no fluid particle
crosses (tests/unit/test_solver.py::test_dam_break_no_leak).

Backstop: a fluid particle that still reaches a walled side of the box (the floor and the side
walls; the top is open) is put back on the wall line with its outward velocity removed, and
counted (`wall_backstop`; the run reports the count as wall_catches). It is a last resort, not
the wall: the dam break never needs it (tests/unit/test_solver.py), the Fig. 1 streams at their
defaults rarely (0–2 catches in ~19,000 steps, `make fig1` with `verlet`; 1–9 with `leapfrog`),
and jets that hit a wall at a fifth of the sound speed (c0_factor = 5), which went through the
first wall row before it existed, up to ~100 a run (the stability map).

Notes: give the walls ⌈h/dx⌉ layers at the fluid's spacing; a thinner wall lets fast fluid through.
"""

import numba

from .eos import density
from .jit import jit, pjit
from .kernels import weight_shape
from .neighbours import cell_coords, separation, stencil_range
from .params import KERNEL_SHAPES
from .state import FLUID, WALL

WENDLAND = KERNEL_SHAPES["wendland"]


@pjit
def wall_pressure(pa, g, cell_start, order, cell_of, n_grid, prm, gx, gy):
    """Adami's extrapolated pressure, density and ghost velocity for every wall particle.

    gx, gy (m/s²): the body force now (gravity, eased in or not, or a driving force).
    """
    x, v, rho, p, kind = pa.x, pa.v, pa.rho, pa.p, pa.kind
    h = prm.h
    h2 = h * h
    # Shepard weights in the run's kernel shape (the constant cancels).
    wendland = prm.kernel_shape == WENDLAND
    sign = -1.0 if prm.no_slip else 1.0
    for k in numba.prange(n_grid):
        i = order[k]
        if kind[i] != WALL:
            continue
        xi = x[i, 0]
        yi = x[i, 1]
        sw = 0.0
        spw = 0.0
        srx = 0.0
        sry = 0.0
        svx = 0.0
        svy = 0.0
        cx, cy = cell_coords(cell_of[i], g)
        for row in range(-1, 2):
            for part in range(2):
                s, e = stencil_range(cell_start, g, cx, cy, row, part, False)
                for kk in range(s, e):
                    j = order[kk]
                    if kind[j] != FLUID:
                        continue
                    dx, dy = separation(xi, yi, x[j, 0], x[j, 1], g)
                    r2 = dx * dx + dy * dy
                    if r2 >= h2:
                        continue
                    w = weight_shape(r2, h, wendland)
                    sw += w
                    spw += p[j] * w
                    srx += rho[j] * dx * w
                    sry += rho[j] * dy * w
                    svx += v[j, 0] * w
                    svy += v[j, 1] * w
        if sw > 0.0:
            pw = (spw + gx * srx + gy * sry) / sw
            if prm.clamp_pressure and pw < 0.0:
                pw = 0.0
            p[i] = pw
            rho[i] = density(pw, prm)
            v[i, 0] = sign * svx / sw
            v[i, 1] = sign * svy / sw
        else:
            p[i] = 0.0
            rho[i] = prm.rho0
            v[i, 0] = 0.0
            v[i, 1] = 0.0


@jit(inline="always")
def backstop_one(x, v, i, prm):
    """The backstop for fluid particle i (see `wall_backstop`); 1 if it was caught, else 0."""
    hit = 0
    if not prm.periodic_x:
        if x[i, 0] < prm.xmin:
            x[i, 0] = prm.xmin
            v[i, 0] = max(v[i, 0], 0.0)
            hit = 1
        elif x[i, 0] > prm.xmax:
            x[i, 0] = prm.xmax
            v[i, 0] = min(v[i, 0], 0.0)
            hit = 1
    if not prm.periodic_y and x[i, 1] < prm.ymin:
        x[i, 1] = prm.ymin
        v[i, 1] = max(v[i, 1], 0.0)
        hit = 1
    return hit


@pjit
def wall_backstop(x, v, kind, active, prm):
    """Put fluid that crossed the floor or a side wall back on it, outward velocity removed.

    x (N, 2) m, v (N, 2) m/s, changed in place; returns how many particles were caught. Sides on
    a periodic axis have no wall; the top of the box is open (the solver's guard watches it).
    """
    caught = 0
    for i in numba.prange(x.shape[0]):
        if active[i] and kind[i] == FLUID:
            caught += backstop_one(x, v, i, prm)
    return caught


@jit
def clamp_damp(x, v, kind, active, prm):
    """The report's walls: clamp positions into the box, reverse and damp normal velocity, cap speed."""
    for i in range(x.shape[0]):
        if not active[i] or kind[i] != FLUID:
            continue
        if not prm.periodic_x:
            if x[i, 0] < prm.xmin:
                x[i, 0] = prm.xmin
                if v[i, 0] < 0.0:
                    v[i, 0] = -prm.wall_damp * v[i, 0]
            elif x[i, 0] > prm.xmax:
                x[i, 0] = prm.xmax
                if v[i, 0] > 0.0:
                    v[i, 0] = -prm.wall_damp * v[i, 0]
        if not prm.periodic_y:
            if x[i, 1] < prm.ymin:
                x[i, 1] = prm.ymin
                if v[i, 1] < 0.0:
                    v[i, 1] = -prm.floor_damp * v[i, 1]
            elif x[i, 1] > prm.ymax:
                x[i, 1] = prm.ymax
                if v[i, 1] > 0.0:
                    v[i, 1] = -prm.wall_damp * v[i, 1]
        if prm.v_max > 0.0:
            s2 = v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1]
            if s2 > prm.v_max * prm.v_max:
                v[i, 0] *= prm.velocity_damp
                v[i, 1] *= prm.velocity_damp


@jit
def wrap_periodic(x, kind, active, prm):
    """Bring fluid positions back into [min, max) along periodic axes."""
    lx = prm.xmax - prm.xmin
    ly = prm.ymax - prm.ymin
    for i in range(x.shape[0]):
        if not active[i] or kind[i] != FLUID:
            continue
        if prm.periodic_x:
            x[i, 0] = prm.xmin + (x[i, 0] - prm.xmin) % lx
        if prm.periodic_y:
            x[i, 1] = prm.ymin + (x[i, 1] - prm.ymin) % ly
