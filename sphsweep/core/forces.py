"""Pair forces of SPH: density summation, pressure and viscous accelerations, continuity, gravity.

For fluid particle i and neighbour j (fluid or wall) with x_ij = x_i − x_j, r = |x_ij| < h:

density summation:     ρ_i = Σ_j m_j W_ij  (j = i included)
pressure, `muller`:    a_i = −Σ_j m_j (p_i + p_j) / (2 ρ_i ρ_j) ∇W_ij    (Müller et al. 2003, eq. 10)
pressure, `momentum`:  a_i = −Σ_j m_j (p_i/ρ_i² + p_j/ρ_j²) ∇W_ij        (Monaghan 1992)
viscosity, `muller`:   a_i = μ Σ_j m_j (v_j − v_i) / (ρ_i ρ_j) ∇²W_ij       (Müller et al. 2003, eq. 14)
viscosity, `morris`:   a_i = Σ_j m_j 2μ (x_ij·∇W_ij) / (ρ_i ρ_j (r² + 0.01 h²)) v_ij   (Morris et al. 1997)
continuity:            dρ_i/dt = ρ_i Σ_j (m_j/ρ_j) v_ij·∇W_ij
                                 + δ h c0 Σ_j (m_j/ρ_j) ψ_ij·∇W_ij,  ψ_ij = 2(ρ_j − ρ_i) x_ji/(r² + 0.01h²)
                                 (δ-SPH density diffusion, Molteni & Colagrossi 2009; fluid pairs only)
artificial viscosity:  a_i += −Σ_j m_j Π_ij ∇W_ij for approaching pairs (v_ij·x_ij < 0),
                       Π_ij = −α c0 μ_ij / ρ̄_ij,  μ_ij = ĥ v_ij·x_ij / (r² + 0.01 ĥ²),  ĥ = h/2
                       (Monaghan 1992; α ≈ 0.01–0.1 damps impacts and splashes, 0 skips it)
wall contact:          a_i += K (1 − r/dx)² x̂_iw / dx for a wall particle w closer than dx,
                       K = wall_repulsion · c0² (a short-range repulsive wall force in the manner
                       of Monaghan & Kajtar 2009; 0 skips it). At rest the first fluid row is dx
                       from the first wall row, where it vanishes; it only stops fluid that has
                       thinned below ρ0 (spray under the pressure clamp feels no pressure) from
                       sliding into a wall.
gravity:               a_i += g

Both pressure forms are antisymmetric in i, j, so they conserve momentum to round-off
(tests/unit/test_forces.py::test_momentum_conserved). Each term is skipped outright when its switch
is off (μ = 0, δ = 0, summation density): a scene pays only for what it asks for.

Notes: the kernels are those of kernels.py, poly6 for W and spiky for ∇W (cg < 0).
"""

import math

import numba
import numpy as np

from .jit import pjit
from .neighbours import row_ranges, separation, stencil_row
from .params import DENSITY_FORMS, PRESSURE_FORMS, VISCOSITY_FORMS
from .state import FLUID

MOMENTUM = PRESSURE_FORMS["momentum"]
VISC_MULLER = VISCOSITY_FORMS["muller"]
VISC_MORRIS = VISCOSITY_FORMS["morris"]
CONTINUITY = DENSITY_FORMS["continuity"]


@pjit
def density_summation(pa, g, cell_start, order, cell_of, n_grid, prm):
    """ρ_i = Σ_j m_j W_poly6(r_ij) for every fluid particle in the grid (kg/m³)."""
    x, rho, mass, kind = pa.x, pa.rho, pa.mass, pa.kind
    h2 = prm.h * prm.h
    cw = prm.cw
    for k in numba.prange(n_grid):
        i = order[k]
        if kind[i] != FLUID:
            continue
        c = cell_of[i]
        cx = c % g.ncx
        cy = c // g.ncx
        xi = x[i, 0]
        yi = x[i, 1]
        acc = 0.0
        for dyc in range(-1, 2):
            ry = stencil_row(g, cy, dyc)
            if ry < 0:
                continue
            s0, e0, s1, e1 = row_ranges(cell_start, g, ry, cx)
            for part in range(2):
                s = s0 if part == 0 else s1
                e = e0 if part == 0 else e1
                for kk in range(s, e):
                    j = order[kk]
                    dx, dy = separation(xi, yi, x[j, 0], x[j, 1], g)
                    q = h2 - (dx * dx + dy * dy)
                    if q > 0.0:
                        acc += mass[j] * q * q * q
        rho[i] = cw * acc


@pjit
def fluid_forces(pa, g, cell_start, order, cell_of, n_grid, prm, gx, gy):
    """Accelerations a (N, 2) (m/s²), density rates drho (N,) and neighbour counts nnb of fluid particles.

    gx, gy (m/s²) is the body force added to a: the report's scheme adds gravity elsewhere and
    passes 0. Coincident particles (r = 0) exert no force on each other (∇W is 0 there).
    """
    x, v, a, rho, drho, p, mass, kind, nnb = pa.x, pa.v, pa.a, pa.rho, pa.drho, pa.p, pa.mass, pa.kind, pa.nnb
    h = prm.h
    h2 = h * h
    eta2 = 0.01 * h2
    cg = prm.cg
    cl = prm.cl
    momentum = prm.pressure_form == MOMENTUM
    visc = prm.viscosity_form if prm.mu > 0.0 else 0
    two_mu = 2.0 * prm.mu
    continuity = prm.density_form == CONTINUITY
    diffusion = continuity and prm.delta > 0.0
    delta_coef = prm.delta * h * prm.c0
    av = prm.av_alpha > 0.0
    rep = prm.wall_repulsion > 0.0
    rep_k = prm.wall_repulsion * prm.c0 * prm.c0 / prm.dx
    rep_r2 = prm.dx * prm.dx
    # α is quoted in the literature for the smoothing length, half our support radius.
    hs = 0.5 * h
    av_coef = prm.av_alpha * prm.c0 * hs
    eta2_s = 0.01 * hs * hs
    # Per-particle factors computed once, so the pair loop multiplies instead of dividing.
    n = x.shape[0]
    irho = np.empty(n)
    prho2 = np.empty(n)
    vol = np.empty(n)
    for k in numba.prange(n_grid):
        j = order[k]
        ir = 1.0 / rho[j]
        irho[j] = ir
        prho2[j] = p[j] * ir * ir
        vol[j] = mass[j] * ir
    for k in numba.prange(n_grid):
        i = order[k]
        if kind[i] != FLUID:
            continue
        c = cell_of[i]
        cx = c % g.ncx
        cy = c // g.ncx
        xi = x[i, 0]
        yi = x[i, 1]
        vxi = v[i, 0]
        vyi = v[i, 1]
        rhoi = rho[i]
        irhoi = irho[i]
        pi_ = p[i]
        pi_rho2 = prho2[i]
        ax = 0.0
        ay = 0.0
        div = 0.0
        dif = 0.0
        cnt = 0
        for dyc in range(-1, 2):
            ry = stencil_row(g, cy, dyc)
            if ry < 0:
                continue
            s0, e0, s1, e1 = row_ranges(cell_start, g, ry, cx)
            for part in range(2):
                s = s0 if part == 0 else s1
                e = e0 if part == 0 else e1
                for kk in range(s, e):
                    j = order[kk]
                    dx, dy = separation(xi, yi, x[j, 0], x[j, 1], g)
                    r2 = dx * dx + dy * dy
                    if r2 >= h2 or j == i:
                        continue
                    cnt += 1
                    if r2 == 0.0:
                        continue
                    r = math.sqrt(r2)
                    q = h - r
                    gw = cg * q * q / r
                    gwx = gw * dx
                    gwy = gw * dy
                    mj = mass[j]
                    if momentum:
                        fp = -mj * (pi_rho2 + prho2[j])
                    else:
                        fp = -0.5 * mj * (pi_ + p[j]) * irhoi * irho[j]
                    ax += fp * gwx
                    ay += fp * gwy
                    if rep and kind[j] != FLUID and r2 < rep_r2:
                        s_ = 1.0 - r / prm.dx
                        f_ = rep_k * s_ * s_ / r
                        ax += f_ * dx
                        ay += f_ * dy
                    wall_j = kind[j] != FLUID
                    if av:
                        # Walls are at rest here too: their ghost velocity is for the viscous term.
                        if wall_j:
                            vdx = vxi * dx + vyi * dy
                        else:
                            vdx = (vxi - v[j, 0]) * dx + (vyi - v[j, 1]) * dy
                        if vdx < 0.0:
                            pij = -av_coef * vdx / ((r2 + eta2_s) * 0.5 * (rhoi + rho[j]))
                            ax -= mj * pij * gwx
                            ay -= mj * pij * gwy
                    # x_ij · ∇W_ij = gw r²
                    if visc != 0 or diffusion:
                        ie = 1.0 / (r2 + eta2)
                    if visc != 0:
                        vx = vxi - v[j, 0]
                        vy = vyi - v[j, 1]
                        if visc == VISC_MORRIS:
                            fv = mj * two_mu * gw * r2 * irhoi * irho[j] * ie
                        else:
                            fv = -prm.mu * mj * cl * q * irhoi * irho[j]
                        ax += fv * vx
                        ay += fv * vy
                    if continuity:
                        # Walls are at rest: their ghost velocity is for the viscous term only.
                        if wall_j:
                            div += vol[j] * (vxi * gwx + vyi * gwy)
                        else:
                            div += vol[j] * ((vxi - v[j, 0]) * gwx + (vyi - v[j, 1]) * gwy)
                            if diffusion:
                                dif += vol[j] * (-2.0 * (rho[j] - rhoi) * ie) * gw * r2
        a[i, 0] = ax + gx
        a[i, 1] = ay + gy
        nnb[i] = cnt
        if continuity:
            drho[i] = rhoi * div + delta_coef * dif
