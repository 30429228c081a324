"""The pair passes of SPH: summation density, and the force and density-rate passes built from the
terms (terms/) for one switch tuple, each combination compiled on demand.

    summation density:  ρ_i = Σ_j m_j W_ij  (j = i included)                      (Monaghan 1992)
    force pass:         a_i = pressure + artificial viscosity + viscosity + wall contact + body force,
                        and, in the continuity form, dρ_i/dt = continuity + density diffusion
    rate pass:          dρ_i/dt alone, with the fluid at x − back·v (the `verlet` integrator's midpoint)

The force and rate passes are one kernel factory, `pair_pass`, over a `PairSwitches` tuple; the
formulas, sources and units are in the term modules. Every pass walks its neighbours through
neighbours.stencil_range. The switches are constants of the compiled pass: LLVM drops the terms that are
off and vectorises the loop over a stencil range (packed sqrt and divide). numba caches every
variant (jit.StableCache), and `pair_pass` builds each at most once per process.
"""

import functools
import math
from typing import NamedTuple

import numba
import numpy as np

from .jit import jit, pjit
from .kernels import kernel_gradient, kernel_weight, weight_shape
from .neighbours import cell_coords, separation, stencil_range
from .params import KERNEL_SHAPES, OPERATORS
from .state import FLUID
from .terms import (artificial_viscosity, continuity, correction, density_diffusion, pressure, shifting,
                    viscosity, wall_contact)

WENDLAND = KERNEL_SHAPES["wendland"]
# viscosity codes (params.VISCOSITY_FORMS): 0 none, 1 muller, 2 morris
VISC_MULLER = 1
VISC_MORRIS = 2
CORRECTED_ALL = OPERATORS["corrected"]
CORRECTED_LAPLACIAN = OPERATORS["laplacian"]
CORRECTED_DIVERGENCE = OPERATORS["divergence"]
CORRECTED_DIVERGENCE_LAPLACIAN = OPERATORS["divergence_laplacian"]

_momentum = pressure.momentum
_muller_pressure = pressure.muller
_monaghan = artificial_viscosity.monaghan
_morris = viscosity.morris
_muller_viscosity = viscosity.muller
_repulsion = wall_contact.repulsion
_divergence = continuity.divergence
_diffusion = density_diffusion.molteni_colagrossi
_hydrostatic_factor = density_diffusion.hydrostatic_factor
# PairSwitches.diffusion: δ-SPH less the hydrostatic density difference; δ-SPH with the
# renormalised density gradients (Antuono et al. 2010).
DIFFUSION_HYDROSTATIC = 2
DIFFUSION_GRADIENT = 3
_concentration_gradient = shifting.concentration_gradient
_moment = correction.moment
_pressure_difference = correction.pressure_difference
_inverse = correction.inverse
_isotropic = correction.isotropic
BULK = correction.BULK
SURFACE = shifting.SURFACE
FULL_SUPPORT = density_diffusion.FULL_SUPPORT


class PairSwitches(NamedTuple):
    """What a pair pass computes; every field is a compile-time constant of its kernel."""

    accelerations: bool  # a and nnb (the force pass); False: dρ/dt alone (the rate pass)
    momentum: bool  # pressure form: Monaghan's momentum form, else Müller's
    viscosity: int  # 0 none, 1 muller, 2 morris
    av: bool  # artificial viscosity
    rep: bool  # wall contact force
    continuity: bool  # dρ/dt by the continuity equation
    # δ-SPH in that rate: 0 none, 1 Molteni & Colagrossi's, 2 less the hydrostatic density difference
    # (DIFFUSION_HYDROSTATIC, model.delta_hydrostatic), 3 less the renormalised density gradients
    # (DIFFUSION_GRADIENT, model.delta_gradient; terms/density_diffusion.py)
    diffusion: int
    periodic: bool  # any periodic axis: minimum-image separations
    wendland: bool  # kernel shape: Wendland C2, else Müller's spiky
    shifting: bool  # ∇C and the free-surface test of particle shifting (with accelerations only)
    # The bulk's corrected operators (terms/correction.py): 0 none, 1 the pressure gradient, the
    # continuity's divergence and the Laplacian (CORRECTED_ALL), 2 the viscous Laplacian alone
    # (CORRECTED_LAPLACIAN), 3 the continuity's divergence alone (CORRECTED_DIVERGENCE); the rate
    # pass takes 1, 3 or 0.
    corrected: int = 0
    # The force pass keeps the Shepard sum in pa.shepard (for the divergence alone's test of the
    # neighbours' supports, passes.pair_pass); it does whenever shifting or a corrected operator
    # computes it anyway.
    surface: bool = False


@pjit
def density_summation(pa, g, cell_start, order, cell_of, n_grid, prm):
    """ρ_i = Σ_j m_j W_ij for every fluid particle in the grid (kg/m³)."""
    x, rho, mass, kind = pa.x, pa.rho, pa.mass, pa.kind
    h = prm.h
    h2 = h * h
    cw = prm.cw
    wendland = prm.kernel_shape == WENDLAND
    for k in numba.prange(n_grid):
        i = order[k]
        if kind[i] != FLUID:
            continue
        xi = x[i, 0]
        yi = x[i, 1]
        acc = 0.0
        cx, cy = cell_coords(cell_of[i], g)
        for row in range(-1, 2):
            for part in range(2):
                s, e = stencil_range(cell_start, g, cx, cy, row, part, False)
                for kk in range(s, e):
                    j = order[kk]
                    dx, dy = separation(xi, yi, x[j, 0], x[j, 1], g)
                    r2 = dx * dx + dy * dy
                    if r2 < h2:
                        acc += mass[j] * weight_shape(r2, h, wendland)
        rho[i] = cw * acc


@jit
def nonzero_positions(flags):
    """The positions k where flags[k] ≠ 0, in order ((M,) int64)."""
    n = 0
    for k in range(flags.shape[0]):
        if flags[k] != 0.0:
            n += 1
    out = np.empty(n, dtype=np.int64)
    n = 0
    for k in range(flags.shape[0]):
        if flags[k] != 0.0:
            out[n] = k
            n += 1
    return out


@functools.lru_cache(maxsize=None)
def pair_pass(sw: PairSwitches):
    """The pair pass compiled for the switches `sw`:
    kernel(pa, g, cell_start, order, cell_of, n_grid, prm, gx, gy, back).

    With sw.accelerations (the force pass) it sets a (N, 2) (m/s²) and nnb (N,) of the fluid in the
    grid, gx, gy (m/s²) being the body force added to a (the report's scheme adds gravity elsewhere
    and passes 0); with sw.continuity, drho (N,) (kg/m³/s), where gx, gy is also the gravity whose
    hydrostatic density difference δ-SPH leaves alone with model.delta_hydrostatic (the rate pass,
    which sets no a, is passed gravity for it). With the gradient form of δ-SPH
    (DIFFUSION_GRADIENT) the pass reads each particle's renormalised density gradient of the last
    rate evaluation from grad_rho (N, 2) (kg/m⁴) and writes this one's. Coincident particles (r = 0) exert no force on each
    other (∇W is 0 there).

    back (s): without accelerations, the fluid is taken at x − back · v (the force pass ignores it,
    and is called with 0). The `verlet` integrator's rate pass runs at the step's midpoint: x the drifted position, v the
    half-step velocity, back = dt/2. The grid is the one built at x; a fluid particle is
    back·|v| ≤ 0.02 h from there (the CFL step), so a pair that is closer than h at the midpoint
    but not found by the stencil lies within 0.04 h of the kernel's edge, where Wendland's
    (h − r)³ gradient is under 10⁻⁴ of its peak.
    """
    accel, momentum, visc, av, rep, cont, diffusion, periodic, wendland, shift, corrected, surface = sw
    hydrostatic = diffusion == DIFFUSION_HYDROSTATIC
    gradient = cont and diffusion == DIFFUSION_GRADIENT
    morris = visc == VISC_MORRIS
    # What is corrected: the pressure gradient (with the divergence and the Laplacian), the
    # continuity's divergence, Morris's Laplacian.
    grad_corr = corrected == CORRECTED_ALL
    both = corrected == CORRECTED_DIVERGENCE_LAPLACIAN
    div_corr = cont and (grad_corr or both or corrected == CORRECTED_DIVERGENCE)
    lap_corr = accel and morris and (grad_corr or both or corrected == CORRECTED_LAPLACIAN)
    # the divergence without the gradient: not next to a wall, nor where M_i is far from isotropic
    div_only = both or corrected == CORRECTED_DIVERGENCE
    corrected = grad_corr or div_corr or lap_corr  # M_i is summed
    # ∇v: for shifting and the corrected Laplacian.
    tensor = shift or lap_corr
    # The Shepard sum marks the free surface for shifting and for the corrected operators.
    shepard = shift or corrected or (surface and accel)
    pad = not periodic
    # A closed x axis has one range per stencil row; a loop over two would keep LLVM from
    # vectorising the inner loop.
    parts = 2 if periodic else 1

    @pjit
    def kernel(pa, g, cell_start, order, cell_of, n_grid, prm, gx, gy, back):
        # The neighbours' data are gathered into contiguous arrays in cell order and the pair body
        # has no data-dependent branch (masks and selects), so the loop over a stencil range
        # vectorises (tests/unit/test_forces.py holds every term to its numpy twin).
        x, v, a, rho, drho, p, mass, kind, nnb = pa.x, pa.v, pa.a, pa.rho, pa.drho, pa.p, pa.mass, pa.kind, pa.nnb
        grad_c = pa.grad_c
        grad_v = pa.grad_v
        # Through a local name: a store through the tuple (pa.shepard[i] = …) inside a prange is
        # dropped without a word (numba issues 7135 and 10338, open; measured here too).
        kernel_sums = pa.shepard
        density_gradient = pa.grad_rho
        cw = prm.cw
        h = prm.h
        h2 = h * h
        # W(0) / cw, the particle's own share of its kernel sum.
        w_self = h**5 if wendland else h**6
        # Morris's and δ-SPH's 0.01 h² and δ h c0 are written for the smoothing length, half our
        # support radius (as the time-step numbers, timestep.py).
        hs = 0.5 * h
        eta2 = 0.01 * hs * hs
        cg = prm.cg
        cl = prm.cl
        mu = prm.mu
        two_mu = 2.0 * prm.mu
        delta_coef = prm.delta * h * prm.c0
        av_coef = prm.av_alpha * prm.c0 * hs
        rep_k = prm.wall_repulsion * prm.c0 * prm.c0 / prm.dx
        inv_dx = 1.0 / prm.dx
        lx = g.lx
        ly = g.ly
        ilx = 1.0 / lx if lx > 0 else 0.0
        ily = 1.0 / ly if ly > 0 else 0.0
        m = n_grid
        # Neighbour data in cell order (k), contiguous; per-particle factors computed once. The
        # force columns are empty in a pass without accelerations.
        mf = m if accel else 0
        xs = np.empty(m)
        ys = np.empty(m)
        vxs = np.empty(m)
        vys = np.empty(m)
        rhs = np.empty(m)
        vos = np.empty(m)  # m/ρ
        fls = np.empty(m)  # 1 for fluid, 0 for wall
        # The divergence alone: 1 for a neighbour it must not be corrected beside (a wall particle,
        # or one whose support was cut at the last force pass), else 0; one sum of these per
        # particle (a min over the neighbours' sums instead kept LLVM from vectorising the loop:
        # the pass took 2.1 × as long, measured).
        xcl = np.empty(m if div_only else 0)
        # Shifting: 1 for a neighbour whose support was cut at the last force pass, else 0; a
        # particle with one is within a support of a free surface and is not shifted
        # (terms/shifting.py). Gathered before the pair loop writes this pass's sums.
        cuts = np.empty(m if shift else 0)
        # δ-SPH's gradient form: the neighbours' renormalised density gradients of the last rate
        # evaluation (a step behind, so that one pass computes the term: terms/density_diffusion.py),
        # and 1 for a fluid neighbour whose support was whole at the last force pass (FULL_SUPPORT):
        # a pair takes the gradients only between two of those, else the hydrostatic difference.
        grxs = np.empty(m if gradient else 0)
        grys = np.empty(m if gradient else 0)
        gbs = np.empty(m if gradient else 0)
        ms = np.empty(mf)
        prs = np.empty(mf)  # p/ρ²
        pps = np.empty(mf)  # p
        irs = np.empty(mf)  # 1/ρ
        for k in numba.prange(m):
            j = order[k]
            f = 1.0 if kind[j] == FLUID else 0.0
            if accel:
                xs[k] = x[j, 0]
                ys[k] = x[j, 1]
            else:
                # The fluid at the midpoint; walls stay where they are (their stored velocity
                # is the viscous term's ghost).
                xs[k] = x[j, 0] - back * (f * v[j, 0])
                ys[k] = x[j, 1] - back * (f * v[j, 1])
            # The force pass keeps the walls' ghost velocity for the viscous term; the rate pass
            # needs them at rest only.
            vxs[k] = v[j, 0] if accel else f * v[j, 0]
            vys[k] = v[j, 1] if accel else f * v[j, 1]
            r = rho[j]
            rhs[k] = r
            if cont or shepard:
                vos[k] = mass[j] / r
            fls[k] = f
            if div_only:
                xcl[k] = (1.0 - f) + (1.0 if kernel_sums[j] < BULK else 0.0)
            if shift:
                cuts[k] = 1.0 if kernel_sums[j] < BULK else 0.0
            if gradient:
                gb = f * (1.0 if kernel_sums[j] >= FULL_SUPPORT else 0.0)
                gbs[k] = gb
                grxs[k] = gb * density_gradient[j, 0]
                grys[k] = gb * density_gradient[j, 1]
            if accel:
                ir = 1.0 / r
                ms[k] = mass[j]
                pps[k] = p[j]
                prs[k] = p[j] * ir * ir
                irs[k] = ir
        # The fluid's positions in cell order, compacted: cells are numbered row by row and the
        # fluid lies low in a tall tank, so a prange over all of `order` handed one thread the
        # fluid and the other mostly wall particles to skip (1.5× on 2 threads instead of ~2×).
        fluid_k = nonzero_positions(fls)
        n_fluid = fluid_k.shape[0]
        for q_ in numba.prange(n_fluid):
            k = fluid_k[q_]
            i = order[k]
            xi = xs[k]
            yi = ys[k]
            vxi = vxs[k]
            vyi = vys[k]
            rhoi = rhs[k]
            # δ-SPH less the hydrostatic density difference: ρ^H_ij = −hgx dx − hgy dy
            # (terms/density_diffusion.py); 0 without model.delta_hydrostatic.
            hf = _hydrostatic_factor(rhoi, prm) if (hydrostatic or gradient) else 0.0
            hgx = hf * gx
            hgy = hf * gy
            if accel:
                irhoi = irs[k]
                pi_ = pps[k]
                pi_rho2 = prs[k]
            if gradient:
                grix = grxs[k]
                griy = grys[k]
                gbi = gbs[k]
            # gradient: the fluid neighbours' moment and Σ V_j (ρ_j − ρ_i) ∇W_ij, for this
            # evaluation's renormalised density gradient
            fmxx = 0.0
            fmxy = 0.0
            fmyy = 0.0
            rgx = 0.0
            rgy = 0.0
            ax = 0.0
            ay = 0.0
            gcx = 0.0
            gcy = 0.0
            shep = 0.0
            # corrected: the momentum form's pressure and Morris's sum apart (kept at a surface),
            # the moment M_i and the difference-form sum (used in the bulk).
            pmx = 0.0
            pmy = 0.0
            vsx = 0.0
            vsy = 0.0
            mxx = 0.0
            mxy = 0.0
            myy = 0.0
            dpx = 0.0
            dpy = 0.0
            # shifting: Σ_j V_j (v_j − v_i) ⊗ ∇W_ij, for ∇v (terms/shifting.py)
            txx = 0.0
            txy = 0.0
            tyx = 0.0
            tyy = 0.0
            # corrected: the continuity's Σ V_j (v_j − v_i) ⊗ ∇W_ij, and Σ_j f_ij x_ij of Morris's sum
            cxx = 0.0
            cxy = 0.0
            cyx = 0.0
            cyy = 0.0
            fvx = 0.0
            fvy = 0.0
            fr2 = 0.0
            div = 0.0
            dif = 0.0
            cnt = 0.0
            wnb = 0.0
            ncut = 0.0
            cx, cy = cell_coords(cell_of[i], g)
            for row in range(-1, 2):
                for part in range(parts):
                    s, e = stencil_range(cell_start, g, cx, cy, row, part, pad)
                    # Views of the range, indexed from 0 (neighbours.stencil_range: why).
                    xs_ = xs[s:e]
                    ys_ = ys[s:e]
                    vxs_ = vxs[s:e]
                    vys_ = vys[s:e]
                    rhs_ = rhs[s:e]
                    vos_ = vos[s:e]
                    fls_ = fls[s:e]
                    if accel:
                        # Not in the rate pass: a view costs a few instructions per range, which is
                        # a tenth of the rate pass's pair work at 20 neighbours (measured).
                        ms_ = ms[s:e]
                        prs_ = prs[s:e]
                        pps_ = pps[s:e]
                        irs_ = irs[s:e]
                    for kk in range(e - s):
                        dx = xi - xs_[kk]
                        dy = yi - ys_[kk]
                        if periodic:
                            if g.periodic_x:
                                dx -= lx * math.floor(dx * ilx + 0.5)
                            if g.periodic_y:
                                dy -= ly * math.floor(dy * ily + 0.5)
                        r2 = dx * dx + dy * dy
                        # Outside the support, and the particle itself (r = 0), weigh zero.
                        inside = 1.0 if (r2 < h2 and r2 > 0.0) else 0.0
                        r2s = r2 if r2 > 0.0 else h2
                        r = math.sqrt(r2s)
                        gw = kernel_gradient(r, inside, h, cg, wendland)
                        fj = fls_[kk]
                        # Walls are at rest for the artificial viscosity and continuity.
                        if accel:
                            vxc = vxi - fj * vxs_[kk]
                            vyc = vyi - fj * vys_[kk]
                        else:
                            vxc = vxi - vxs_[kk]
                            vyc = vyi - vys_[kk]
                        if corrected:
                            mxx_, mxy_, myy_ = _moment(vos_[kk], gw, dx, dy)
                            mxx += mxx_
                            mxy += mxy_
                            myy += myy_
                            if div_only:
                                wnb += inside * xcl[s + kk]
                            if div_corr:
                                # Σ V_j (v_j − v_i) ⊗ ∇W_ij with the walls at rest, for ∇·v
                                cgx = vos_[kk] * gw * dx
                                cgy = vos_[kk] * gw * dy
                                cxx -= cgx * vxc
                                cxy -= cgy * vxc
                                cyx -= cgx * vyc
                                cyy -= cgy * vyc
                        if accel:
                            mj = ms_[kk]
                            if momentum:
                                fp = _momentum(mj, pi_rho2, prs_[kk])
                            else:
                                fp = _muller_pressure(mj, pi_, pps_[kk], irhoi, irs_[kk])
                            if grad_corr:
                                pmx += fp * (gw * dx)
                                pmy += fp * (gw * dy)
                                fp = 0.0
                                dpx_, dpy_ = _pressure_difference(vos_[kk], pps_[kk] - pi_, gw, dx, dy)
                                dpx += dpx_
                                dpy += dpy_
                            if av:
                                fp += _monaghan(mj, vxc * dx + vyc * dy, r2s, eta2, rhoi, rhs_[kk], av_coef)
                            ax += fp * (gw * dx)
                            ay += fp * (gw * dy)
                            if visc != 0:
                                if morris:
                                    fv = _morris(mj, gw, r2, eta2, irhoi, irs_[kk], two_mu)
                                else:
                                    q = h - r
                                    q = q if q > 0.0 else 0.0
                                    fv = _muller_viscosity(mj, cl, inside, q, irhoi, irs_[kk], mu)
                                if lap_corr:
                                    vsx += fv * (vxi - vxs_[kk])
                                    vsy += fv * (vyi - vys_[kk])
                                    fvx += fv * dx
                                    fvy += fv * dy
                                    fr2 += fv * r2
                                else:
                                    ax += fv * (vxi - vxs_[kk])
                                    ay += fv * (vyi - vys_[kk])
                            if rep:
                                frep = _repulsion(r, inside, fj, rep_k, inv_dx)
                                ax += frep * dx
                                ay += frep * dy
                            cnt += inside
                            if shift:
                                cx_, cy_ = _concentration_gradient(vos_[kk], gw, dx, dy)
                                gcx += cx_
                                gcy += cy_
                                ncut += inside * cuts[s + kk]
                            if tensor:
                                # Σ V_j (v_j − v_i) ⊗ ∇W_ij with the walls' ghost velocity, for ∇v
                                vg = vos_[kk] * gw
                                uxj = vxs_[kk] - vxi
                                uyj = vys_[kk] - vyi
                                txx += vg * dx * uxj
                                txy += vg * dy * uxj
                                tyx += vg * dx * uyj
                                tyy += vg * dy * uyj
                        if shepard:
                            shep += vos_[kk] * kernel_weight(r, r2, inside, h, wendland)
                        if cont:
                            div += _divergence(vos_[kk], gw, vxc, vyc, dx, dy)
                            if diffusion:
                                if hydrostatic:
                                    rj = rhs_[kk] + hgx * dx + hgy * dy
                                elif gradient:
                                    # Two whole supports: the gradients; else the hydrostatic
                                    # difference (terms/density_diffusion.py: why).
                                    both = gbi * gbs[s + kk]
                                    rj = rhs_[kk] + (1.0 - both) * (hgx * dx + hgy * dy)
                                else:
                                    rj = rhs_[kk]
                                if gradient:
                                    # 2 (ρ_j − ρ_i) + (⟨∇ρ⟩_i + ⟨∇ρ⟩_j)·x_ij: 0 pair by pair
                                    # for a linear ρ; limited to between 0 and the difference
                                    # alone, so that no pair diffuses backwards or more. The
                                    # term is linear in ρ_j − ρ_i, so the limit is a clip of
                                    # this to [min(0, fd), max(0, fd)], with no division.
                                    fd = 2.0 * (rj - rhoi)
                                    ft = fd + both * ((grix + grxs[s + kk]) * dx
                                                      + (griy + grys[s + kk]) * dy)
                                    lo = fd if fd < 0.0 else 0.0
                                    hi = fd if fd > 0.0 else 0.0
                                    ft = ft if ft > lo else lo
                                    ft = ft if ft < hi else hi
                                    rj = rhoi + 0.5 * ft
                                dif += _diffusion(fj, vos_[kk], rhoi, rj, gw, r2, eta2, wendland)
                                if gradient:
                                    if corrected:
                                        # the fluid's share of M_i's sum (written once)
                                        fmxx += fj * mxx_
                                        fmxy += fj * mxy_
                                        fmyy += fj * myy_
                                    else:
                                        fmxx_, fmxy_, fmyy_ = _moment(fj * vos_[kk], gw, dx, dy)
                                        fmxx += fmxx_
                                        fmxy += fmxy_
                                        fmyy += fmyy_
                                    dr = fj * vos_[kk] * (rhs_[kk] - rhoi) * gw
                                    rgx += dr * dx
                                    rgy += dr * dy
            full = True
            bulk = False
            ok = False
            kernel_sum = 1.0
            ixx = 1.0
            ixy = 0.0
            iyy = 1.0
            if shepard:
                # Not at a free surface (terms/shifting.py, terms/correction.py: why).
                kernel_sum = cw * (shep + vos[k] * w_self)
                full = kernel_sum >= SURFACE
                if shift:
                    full = full and ncut == 0.0
                bulk = kernel_sum >= BULK
            ok_lap = False
            if corrected:
                ixx, ixy, iyy, ok = _inverse(mxx, mxy, myy)
                ok = ok and bulk
                # The Laplacian (and the gradient) are corrected in the whole bulk.
                ok_lap = ok
                if div_only:
                    # not next to a wall nor a cut support, nor where M_i is far from isotropic
                    # (terms/correction.py)
                    ok = ok and wnb == 0.0 and _isotropic(mxx, mxy, myy)
                if (ok_lap if lap_corr else ok) and tensor:
                    # ∇v = T M⁻¹ row by row (M symmetric): exact for a linear field.
                    txx, txy = ixx * txx + ixy * txy, ixy * txx + iyy * txy
                    tyx, tyy = ixx * tyx + ixy * tyy, ixy * tyx + iyy * tyy
                if ok and div_corr:
                    div = -(cxx * ixx + cxy * ixy + cyx * ixy + cyy * iyy)
            if accel:
                if grad_corr or lap_corr:
                    if ok_lap:
                        if grad_corr:
                            ax -= irhoi * (ixx * dpx + ixy * dpy)
                            ay -= irhoi * (ixy * dpx + iyy * dpy)
                        if lap_corr:
                            # Morris's sum less its first-order term (x_ij·∇v_i), renormalised by
                            # its own value for |x|²/2 (whose Laplacian is 2): −Σ f_ij r² ρ_i/(2μ),
                            # so that its 0.01 ĥ² regularisation is compensated too.
                            lap = -2.0 * two_mu * irhoi / fr2 if fr2 < 0.0 else 1.0
                            ax += lap * (vsx - fvx * txx - fvy * txy)
                            ay += lap * (vsy - fvx * tyx - fvy * tyy)
                    else:
                        # (pmx, pmy: 0 when only the Laplacian is corrected)
                        ax += pmx + vsx
                        ay += pmy + vsy
                a[i, 0] = ax + gx
                a[i, 1] = ay + gy
                nnb[i] = int(cnt)
                if shepard:
                    kernel_sums[i] = kernel_sum
                if shift:
                    grad_v[i, 0] = txx if full else 0.0
                    grad_v[i, 1] = txy if full else 0.0
                    grad_v[i, 2] = tyx if full else 0.0
                    grad_v[i, 3] = tyy if full else 0.0
                    grad_c[i, 0] = gcx if full else 0.0
                    grad_c[i, 1] = gcy if full else 0.0
            if cont:
                drho[i] = rhoi * div + delta_coef * dif
            if gradient:
                gxx, gxy, gyy, gok = _inverse(fmxx, fmxy, fmyy)
                density_gradient[i, 0] = (gxx * rgx + gxy * rgy) if gok else 0.0
                density_gradient[i, 1] = (gxy * rgx + gyy * rgy) if gok else 0.0

    return kernel
