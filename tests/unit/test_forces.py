"""The pair passes against twins built from the terms' numpy forms (terms/*.py, with their own kernel
constants) over a brute-force pair list, with wall particles and periodic axes (the force pass's
switch tuples in test_force_pass.py, on these twins); and momentum conservation of both pressure
forms."""

import itertools

import numpy as np
import pytest

from sphsweep.core import terms
from sphsweep.core.eos import column_pressure_np, density_np, pressure_np
from sphsweep.core.models import get_model, params
from sphsweep.core.params import OPERATORS
from sphsweep.core.neighbours import Grid, build_grid, make_grid, pairs_brute
from sphsweep.core.passes import DIFFUSION_GRADIENT, DIFFUSION_HYDROSTATIC, PairSwitches, density_summation, pair_pass
from sphsweep.core.rhs import switches
from sphsweep.core.solver import Solver
from sphsweep.core.state import FLUID, Domain, Particles
from sphsweep.core.terms import (artificial_viscosity, continuity, correction, density_diffusion, pressure,
                                 shifting, viscosity, wall_contact)
from sphsweep.scenes import get_scene

DX = 0.02
BOX = Domain(0.0, 0.4, 0.0, 0.4, periodic_x=True, periodic_y=True)


def jittered_box(seed=0, n=20):
    rng = np.random.default_rng(seed)
    g = (np.stack(np.meshgrid(np.arange(n), np.arange(n)), -1).reshape(-1, 2) + 0.5) * DX
    x = g + rng.uniform(-0.2, 0.2, g.shape) * DX
    v = rng.normal(0, 0.5, g.shape)
    rho = 1000.0 * (1 + rng.uniform(-0.01, 0.01, len(x)))
    p = rng.uniform(0, 2e3, len(x))
    return Particles(x=x, v=v, rho=rho, p=p, mass=np.full(len(x), 1000 * DX * DX),
                     kind=np.full(len(x), FLUID, np.int8), active=np.ones(len(x), bool))


def flowing(scene, mu, steps=150):
    """A tank (or channel) state with the flow under way and the walls' states extrapolated."""
    case = get_scene(scene).build(get_model("wcsph"), mu, n_particles=400)
    s = Solver(case.particles, case.domain, case.params, case.emitters)
    s.advance_to(float("inf"), max_steps=steps)
    return s.state.copy(), case.domain, case.params


def pair_list(st, domain, h):
    """(i, j, x_ij) over every pair within h with i fluid, by brute force and minimum image."""
    ij = pairs_brute(st.x, st.active, domain, h)
    ij = ij[st.kind[ij[:, 0]] == FLUID]
    i, j = ij[:, 0], ij[:, 1]
    xij = st.x[i] - st.x[j]
    for axis, periodic, length in ((0, domain.periodic_x, domain.lx), (1, domain.periodic_y, domain.ly)):
        if periodic:
            xij[:, axis] -= length * np.round(xij[:, axis] / length)
    return i, j, xij


def kernel_sums(st, i, j, xij, prm, wendland=True):
    """(N,) Σ_j V_j W_ij, self included, over the pair list (i, j, x_ij): the Shepard sum."""
    w = terms.wendland_np if wendland else terms.poly6_np
    out = st.mass / st.rho * w(0.0, prm.h)
    np.add.at(out, i, st.mass[j] / st.rho[j] * w(np.linalg.norm(xij, axis=1), prm.h))
    return out


def twin(st, domain, prm, sw: PairSwitches, g=(0.0, 0.0)):
    """a (N, 2), dρ/dt (N,), neighbour counts and, with shifting, ∇C (N, 2) of the fluid from the
    terms' numpy twins."""
    i, j, xij = pair_list(st, domain, prm.h)
    grad = (terms.wendland_gradient_np if sw.wendland else terms.spiky_gradient_np)(xij, prm.h)
    wall_j = st.kind[j] != FLUID
    rho_i, rho_j, m_j = st.rho[i], st.rho[j], st.mass[j]
    # Walls at rest for the artificial viscosity and continuity, their ghost velocity for viscosity.
    v_rest = st.v[i] - np.where(wall_j[:, None], 0.0, st.v[j])
    v_ghost = st.v[i] - st.v[j]
    form = pressure.momentum_np if sw.momentum else pressure.muller_np
    pres = np.zeros((st.n, 2))
    np.add.at(pres, i, form(m_j, st.p[i], st.p[j], rho_i, rho_j, grad))
    visc = np.zeros((st.n, 2))
    fvx = np.zeros((st.n, 2))  # Σ_j f_ij x_ij of Morris's sum (its first-order term)
    fr2 = np.zeros(st.n)  # Σ_j f_ij r², its value for |x|²/2 times −2μ/ρ_i
    acc = np.zeros_like(xij)
    if sw.av:
        acc += artificial_viscosity.monaghan_np(m_j, v_rest, xij, rho_i, rho_j, prm.av_alpha,
                                                prm.c0, prm.h, grad)
    if sw.viscosity == 2:
        np.add.at(visc, i, viscosity.morris_np(m_j, v_ghost, xij, rho_i, rho_j, prm.mu, prm.h, grad))
        f_ij = viscosity.morris_np(m_j, np.ones_like(xij), xij, rho_i, rho_j, prm.mu, prm.h, grad)
        np.add.at(fvx, i, f_ij * xij)
        np.add.at(fr2, i, f_ij[:, 0] * np.einsum("pk,pk->p", xij, xij))
    elif sw.viscosity == 1:
        lap = terms.viscosity_laplacian_np(np.linalg.norm(xij, axis=1), prm.h)
        np.add.at(visc, i, viscosity.muller_np(m_j, v_ghost, rho_i, rho_j, prm.mu, lap))
    if sw.rep:
        acc += wall_contact.repulsion_np(xij, wall_j, prm.wall_repulsion * prm.c0**2, prm.dx)
    # Full kernel support (self included): where shifting moves and the corrected operators apply.
    kernel_sum = kernel_sums(st, i, j, xij, prm, sw.wendland)
    full = kernel_sum >= shifting.SURFACE
    # ∇v = Σ V_j (v_j − v_i) ⊗ ∇W_ij (walls' ghost velocity), times M⁻¹ where corrected.
    grad_v = np.zeros((st.n, 2, 2))
    np.add.at(grad_v, i, shifting.velocity_gradient_np(m_j, rho_j, -v_ghost, grad))
    div = np.zeros(st.n)
    np.add.at(div, i, continuity.divergence_np(m_j, rho_j, v_rest, grad))
    # corrected 1: every operator; 2: Morris's Laplacian alone (nothing without Morris's sum); 3: the
    # continuity's divergence alone (nothing without the continuity rate); 4: both of 2 and 3.
    lap_on = sw.viscosity == 2 and sw.corrected in (1, 2, 4)
    div_on = sw.continuity and sw.corrected in (1, 3, 4)
    if sw.corrected == 1 or lap_on or div_on:
        mom = np.zeros((st.n, 2, 2))
        np.add.at(mom, i, correction.moment_np(m_j, rho_j, xij, grad))
        dp = np.zeros((st.n, 2))
        np.add.at(dp, i, correction.pressure_difference_np(m_j, rho_j, st.p[i], st.p[j], grad))
        tr = np.trace(mom, axis1=1, axis2=2)
        ok = (kernel_sum >= correction.BULK) & (np.linalg.det(mom) > 1e-3 * 0.25 * tr**2) & (tr > 0)
        ok_div = ok
        if sw.corrected in (3, 4):
            # The divergence without the gradient: not next to a wall, nor where M_i is far from
            # isotropic, nor where a neighbour's support was cut at the last force evaluation
            # (st.shepard).
            near_wall = np.bincount(i[wall_j], minlength=st.n) > 0
            near_surface = np.bincount(i[st.shepard[j] < correction.BULK], minlength=st.n) > 0
            ok_div = ok & ~near_wall & ~near_surface & (np.linalg.det(mom) > correction.ISO * 0.25 * tr**2)
        inv_m = np.linalg.inv(np.where(ok[:, None, None], mom, np.eye(2)))
        # ∇v is corrected where the Laplacian (or the gradient) is, else where the divergence is.
        ok_v = ok if (lap_on or sw.corrected == 1) else ok_div
        grad_v = np.where(ok_v[:, None, None], np.einsum("nac,ncb->nab", grad_v, inv_m), grad_v)
        if sw.corrected == 1:
            pres = np.where(ok[:, None], -np.einsum("nab,nb->na", inv_m, dp) / st.rho[:, None], pres)
        if lap_on:
            norm = np.where(fr2 < 0, -4 * prm.mu / st.rho / np.where(fr2 < 0, fr2, -1.0), 1.0)
            consistent = (visc - np.einsum("nab,nb->na", grad_v, fvx)) * norm[:, None]
            visc = np.where(ok[:, None], consistent, visc)
        # ∇·v = tr(T M⁻¹) with the walls at rest; the pass's sum is −∇·v.
        t_rest = np.zeros((st.n, 2, 2))
        np.add.at(t_rest, i, shifting.velocity_gradient_np(m_j, rho_j, -v_rest, grad))
        if div_on:
            div = np.where(ok_div, -np.einsum("nab,nba->n", t_rest, inv_m), div)
    a = pres + visc
    np.add.at(a, i, acc)
    a[st.fluid] += g
    drho = st.rho * div
    if sw.diffusion:
        dif = np.zeros(st.n)
        fluid_j = ~wall_j
        # Compiled with model.delta_hydrostatic (diffusion 2), less the density difference of
        # fluid at rest under g: −(ρ_i / c_i²) g·x_ij, c_i² = dp/dρ at ρ_i (the EOS's own numbers),
        # both at ρ0 for fluid thinner than that.
        eps = 1e-6 * prm.rho0
        rho_e = np.maximum(rho_i, prm.rho0)
        c2 = (pressure_np(rho_e + eps, prm) - pressure_np(rho_e - eps, prm)) / (2 * eps)
        # The gradient form: the gradients between two whole supports (st.shepard, the last force
        # pass's), the hydrostatic difference for every other pair.
        whole = st.shepard >= density_diffusion.FULL_SUPPORT
        both = whole[i] & whole[j] & fluid_j if sw.diffusion == DIFFUSION_GRADIENT else np.zeros(len(i), bool)
        hydrostatic = (sw.diffusion == DIFFUSION_HYDROSTATIC) | ((sw.diffusion == DIFFUSION_GRADIENT) & ~both)
        rho_h = -(rho_e / c2) * (xij @ np.asarray(g, float)) * hydrostatic
        pair = density_diffusion.molteni_colagrossi_np(m_j, rho_i, rho_j, xij, grad, prm.h,
                                                         exact=sw.wendland, rho_h=rho_h)
        if sw.diffusion == DIFFUSION_GRADIENT:
            # less the renormalised density gradients of the last rate evaluation (st.grad_rho),
            # limited pair by pair to between 0 and the difference alone
            pair = pair * density_diffusion.gradient_ratio_np(
                rho_i, rho_j - rho_h, xij, st.grad_rho[i], st.grad_rho[j], both)
        np.add.at(dif, i[fluid_j], pair[fluid_j])
        drho += prm.delta * prm.h * prm.c0 * dif
    nnb = np.bincount(i, minlength=st.n)
    grad_c = None
    if sw.shifting:
        # ∇C = Σ V_j ∇W_ij and ∇v = Σ V_j (v_j − v_i) ⊗ ∇W_ij (times M⁻¹ when corrected), kept where
        # the kernel support is full and no neighbour's was cut at the last force evaluation
        # (st.shepard below BULK): not within a support of a free surface.
        near_cut = np.bincount(i[st.shepard[j] < correction.BULK], minlength=st.n) > 0
        keep = full & ~near_cut
        gc = np.zeros((st.n, 2))
        np.add.at(gc, i, shifting.concentration_gradient_np(m_j, rho_j, grad))
        grad_c = np.where(keep[:, None], gc, 0.0)
        grad_v = np.where(keep[:, None], grad_v.reshape(-1, 4), 0.0)
    return a, drho, nnb, grad_c, grad_v


def compiled_pass(st, domain, prm, sw, g=(0.0, 0.0)):
    grid = Grid(make_grid(domain, prm.h, 3 * prm.h), st.n)
    pa = st.arrays()
    n_grid = build_grid(pa.x, pa.active, grid.spec, grid.cell_start, grid.order, grid.cell_of)
    st.drho[:] = np.nan
    pair_pass(sw)(pa, grid.spec, grid.cell_start, grid.order, grid.cell_of, n_grid, prm, *g, 0.0)
    return st


def test_delta_sph_less_its_hydrostatic_part_matches_its_twin():
    """model.delta_hydrostatic in the rate pass (terms/density_diffusion.py) against the twin, with
    gravity along a slant (both components) in the dam's tank with the flow under way."""
    st, domain, prm = flowing("dam", 0.25)
    prm = prm._replace(delta_hydrostatic=1.0, clamp_pressure=False)
    sw = switches(prm).rate
    assert sw.diffusion and sw.continuity
    g = (3.0, -9.0)
    _, want, _, _, _ = twin(st, domain, prm, sw, g=g)
    _, plain, _, _, _ = twin(st, domain, prm._replace(delta_hydrostatic=0.0), sw._replace(diffusion=1), g=g)
    got = compiled_pass(st, domain, prm, sw, g=g)
    fl = st.fluid
    np.testing.assert_allclose(got.drho[fl], want[fl], rtol=0, atol=1e-10 * np.abs(want[fl]).max())
    # The correction is not nothing: it moves dρ/dt by more than the agreement's tolerance.
    assert np.abs(want[fl] - plain[fl]).max() > 1e-4 * np.abs(want[fl]).max()


def test_hydrostatic_difference_is_taken_at_rho0_in_thinned_fluid():
    """ρ^H's factor ρ/c² (terms/density_diffusion.hydrostatic_factor) against Tait's formula: at
    and above ρ0 it is (ρ0/c0²)(ρ/ρ0)^(2−γ), the compressed column's; below, ρ0/c0², where the
    formula's (ρ/ρ0)^(2−γ) would grow ×412 at 0.3 ρ0 (and had thinned a falling stream's tail
    until its density blew up: the function's docstring)."""
    prm = params(get_model("wcsph"), dx=0.02, mu=0.0, domain=BOX, expected_speed=1.0)
    at_rest = prm.rho0 / prm.c0**2
    for ratio in (1.0, 1.01, 1.05):
        want = at_rest * ratio ** (2.0 - prm.gamma)
        assert density_diffusion.hydrostatic_factor(ratio * prm.rho0, prm) == pytest.approx(want, rel=1e-12)
    for ratio in (0.999, 0.9, 0.3, 1e-3):
        assert density_diffusion.hydrostatic_factor(ratio * prm.rho0, prm) == pytest.approx(at_rest, rel=1e-12)


def fluid_density_gradient(st, domain, prm):
    """(N, 2) the renormalised density gradient over fluid pairs, by brute force."""
    i, j, xij = pair_list(st, domain, prm.h)
    fj = st.kind[j] == FLUID
    i, j, xij = i[fj], j[fj], xij[fj]
    grad = terms.wendland_gradient_np(xij, prm.h)
    return density_diffusion.renormalised_gradient_np(st.n, i, st.mass[j], st.rho[i], st.rho[j], xij, grad)


def test_delta_sph_gradient_form_matches_its_twin():
    """model.delta_gradient in the rate pass (terms/density_diffusion.py) against the twin, in the
    dam's tank with the flow under way: dρ/dt from the gradients it is given (st.grad_rho, the last
    evaluation's) between whole supports and the hydrostatic difference elsewhere, and the
    gradients it writes for the next."""
    st, domain, prm = flowing("dam", 0.25)
    prm = prm._replace(delta_hydrostatic=0.0, delta_gradient=1.0, clamp_pressure=False)
    sw = switches(prm).rate
    assert sw.diffusion == DIFFUSION_GRADIENT and sw.continuity
    fl = st.fluid
    # Gradients of another state than this one's (a step behind, in the solver): the pass must
    # take them as given, not recompute them.
    rng = np.random.default_rng(1)
    given = fluid_density_gradient(st, domain, prm) * (1 + 0.3 * rng.standard_normal((st.n, 1)))
    given[~fl] = 0.0
    st.grad_rho[:] = given
    g = (3.0, -9.0)  # along a slant: both components of the hydrostatic difference
    _, want, _, _, _ = twin(st, domain, prm, sw, g=g)
    _, plain, _, _, _ = twin(st, domain, prm, sw._replace(diffusion=1), g=g)
    new = fluid_density_gradient(st, domain, prm)
    # Both kinds of pairs are there: whole supports in the pool, cut ones at its surface.
    whole = st.shepard[fl] >= density_diffusion.FULL_SUPPORT
    assert 0.2 < whole.mean() < 0.95, whole.mean()
    got = compiled_pass(st, domain, prm, sw, g=g)
    np.testing.assert_allclose(got.drho[fl], want[fl], rtol=0, atol=1e-10 * np.abs(want[fl]).max())
    np.testing.assert_allclose(got.grad_rho[fl], new[fl], rtol=0, atol=1e-9 * np.abs(new[fl]).max())
    # The gradients are not nothing: they move dρ/dt by more than the agreement's tolerance.
    assert np.abs(want[fl] - plain[fl]).max() > 1e-3 * np.abs(want[fl]).max()


def test_delta_sph_gradient_form_is_of_higher_order_for_a_smooth_density():
    """For a smooth density (a sine of one wavelength across the periodic box, 20 and 40 particles
    across, jittered ± 0.2 dx), Molteni & Colagrossi's term is δ h c0 ∇²ρ to leading order, while
    the gradient form's leading term is O(h²) ∇⁴ρ: it is a small fraction of the first and that
    fraction falls with dx."""
    ratios = []
    for n in (20, 40):
        dx = 0.4 / n
        rng = np.random.default_rng(0)
        g = (np.stack(np.meshgrid(np.arange(n), np.arange(n)), -1).reshape(-1, 2) + 0.5) * dx
        x = g + rng.uniform(-0.2, 0.2, g.shape) * dx
        rho = 1000.0 * (1 + 0.01 * np.sin(2 * np.pi * x[:, 0] / 0.4))
        st = Particles(x=x, v=np.zeros_like(x), rho=rho, mass=np.full(len(x), 1000 * dx * dx),
                       kind=np.full(len(x), FLUID, np.int8), active=np.ones(len(x), bool))
        prm = params(get_model("wcsph").with_(delta_hydrostatic=False, delta_gradient=True), dx=dx, mu=0.0,
                     domain=BOX, expected_speed=1.0)
        prm = prm._replace(clamp_pressure=False)
        sw = switches(prm)._replace(split_rate=True).rate
        st.grad_rho[:] = fluid_density_gradient(st, BOX, prm)
        got = compiled_pass(st, BOX, prm, sw).drho.copy()
        plain = compiled_pass(st, BOX, prm, sw._replace(diffusion=1)).drho
        ratios.append(np.sqrt(np.mean(got**2) / np.mean(plain**2)))
    # Measured: 0.048 at 20 across, 0.019 at 40 (rms over rms; the ratio falls as dx^1.4).
    assert ratios[0] < 0.1 and ratios[1] < 0.5 * ratios[0], ratios


@pytest.mark.parametrize("form", ["molteni_colagrossi", "hydrostatic", "gradient"])
def test_delta_sph_leaves_a_column_at_rest_alone(form):
    """A tank at rest with the model's own hydrostatic density (eos.column_pressure_np): dρ/dt is
    δ-SPH's alone (v = 0). Molteni & Colagrossi's term is a Laplacian of ρ: zero in a full support
    for the column's (nearly) linear density, not where the support is cut, at the floor (walls
    are no neighbours of δ-SPH) and the surface, where it pushes the column's density gradient
    away; less the hydrostatic difference it is zero pair by pair to first order in x_ij; less the
    renormalised density gradients (the last evaluation's: the pass is run twice) too."""
    hydrostatic = form != "molteni_colagrossi"
    model = get_model("wcsph").with_(delta_hydrostatic=form == "hydrostatic", delta_gradient=form == "gradient")
    case = get_scene("hydrostatic").build(model, 0.25, n_particles=400)
    st, prm = case.particles, case.params._replace(ramp_time=0.0)
    fl = st.fluid
    H, g = case.info["depth"], case.info["g"]
    st.rho[fl] = density_np(column_pressure_np(st.x[fl, 1], case.info["column_mass"] * g, g, prm), prm)
    st.v[:] = 0.0
    sw = switches(prm).rate
    got = compiled_pass(st, case.domain, prm, sw, g=(0.0, -g))
    if form == "gradient":
        got = compiled_pass(got, case.domain, prm, sw, g=(0.0, -g))
    rate = np.abs(got.drho[fl]) / prm.rho0  # 1/s
    # The scale: the column's density range over the time the term takes to act, δ c0 / h.
    scale = (st.rho[fl].max() - st.rho[fl].min()) / prm.rho0 * prm.delta * prm.c0 / prm.h
    y = st.x[fl, 1]
    floor, surface = y < prm.h, y > y.max() - prm.h
    bulk = ~floor & ~surface
    # Measured at 20 × 20, over the scale: without the correction 0.298 (floor), 0.306 (surface),
    # 0.00056 (between); with it at most 0.0004 anywhere (the second-order remainder; 0.00059 at
    # h = 3 dx, 2026-12-24); the gradient form 0.00020.
    if hydrostatic:
        assert rate.max() < 2e-3 * scale, rate.max() / scale
    else:
        # The cut supports, at the floor and at the surface, move the column's density: the drift
        # of a tank at rest; the full supports in between hardly.
        assert rate[floor].max() > 0.05 * scale and rate[surface].max() > 0.05 * scale
        assert rate[bulk].max() < 0.01 * rate[floor].max()


# 3 is wcsph's default (model.operators = divergence); the standard divergence's compiles are in the
# slow run.
@pytest.mark.parametrize("corrected", [pytest.param(0, marks=pytest.mark.slow), 3])
@pytest.mark.parametrize("scene, mu", [("dam", 0.25), ("poiseuille", 300.0)])
def test_rate_pass_is_the_continuity_twin_at_the_midpoint(scene, mu, corrected):
    """The `verlet` integrator's density pass (the pair pass without accelerations) against the twin's
    continuity rate on a copy whose fluid was moved back by back·v (walls at rest, not moved), on
    the grid built at the unmoved positions; with the corrected divergence (3: model.operators =
    divergence, the default) and the standard one (+solver=wcsph_standard)."""
    st, domain, prm = flowing(scene, mu)
    fl = st.fluid
    # Small enough that no pair crosses the stencil's reach between the two positions.
    back = 0.01 * prm.h / np.abs(st.v[fl]).max()
    moved = st.copy()
    moved.x[fl] -= back * moved.v[fl]
    periodic = domain.periodic_x or domain.periodic_y
    sw = PairSwitches(False, True, 0, False, False, True, True, periodic, True, False, corrected)
    _, ref, _, _, _ = twin(moved, domain, prm, sw)
    if corrected:
        _, plain, _, _, _ = twin(moved, domain, prm, sw._replace(corrected=0))
        # The correction is not nothing here.
        assert np.abs(ref[fl] - plain[fl]).max() > 1e-3 * np.abs(ref[fl]).max()
        if scene == "dam":
            # Nor is the test of the neighbours' supports: with every support taken as full, more
            # particles near the free surface are corrected.
            full = moved.copy()
            full.shepard[:] = 1.0
            _, unbounded, _, _, _ = twin(full, domain, prm, sw)
            assert np.abs(ref[fl] - unbounded[fl]).max() > 1e-3 * np.abs(ref[fl]).max()
    assert np.abs(ref[fl]).max() > 0
    grid = Grid(make_grid(domain, prm.h, 3 * prm.h), st.n)
    pa = st.arrays()
    n_grid = build_grid(pa.x, pa.active, grid.spec, grid.cell_start, grid.order, grid.cell_of)
    st.drho[:] = np.nan
    st.a[:] = np.nan
    pair_pass(sw)(pa, grid.spec, grid.cell_start, grid.order, grid.cell_of, n_grid, prm, 0.0, 0.0, back)
    # The rate pass leaves the accelerations alone.
    assert np.isnan(st.a).all()
    # The corrected divergence goes through M_i⁻¹: 1e-10, as the force pass's sums.
    tol = 1e-10 if corrected else 1e-12
    np.testing.assert_allclose(st.drho[fl], ref[fl], rtol=0, atol=tol * np.abs(ref[fl]).max())


@pytest.mark.parametrize("kernel", ["wendland2d", "muller2d"])
def test_summation_density_matches_its_twin(kernel):
    """ρ_i = Σ_j m_j W_ij with the twin's own W constants: a wrong kernel constant shows here (the
    lattice mass, derived from the code's constant, would hide it in a run)."""
    model = get_model("wcsph").with_(kernel=kernel)
    prm = params(model, dx=DX, mu=0.0, domain=BOX, expected_speed=2.0)
    st = jittered_box(seed=1)
    grid = Grid(make_grid(BOX, prm.h, 0.0), st.n)
    pa = st.arrays()
    n_grid = build_grid(pa.x, pa.active, grid.spec, grid.cell_start, grid.order, grid.cell_of)
    density_summation(pa, grid.spec, grid.cell_start, grid.order, grid.cell_of, n_grid, prm)
    i, j, xij = pair_list(st, BOX, prm.h)
    w = terms.wendland_np if kernel == "wendland2d" else terms.poly6_np
    want = st.mass * w(0.0, prm.h)
    np.add.at(want, i, st.mass[j] * w(np.linalg.norm(xij, axis=1), prm.h))
    np.testing.assert_allclose(st.rho, want, rtol=1e-12)


@pytest.mark.parametrize("form", ["momentum", "muller"])
def test_momentum_conserved(form):
    model = get_model("wcsph").with_(pressure=form, av_alpha=0.0, clamp_pressure=False)
    prm = params(model, dx=DX, mu=0.0, domain=BOX, expected_speed=2.0, gravity=(0.0, 0.0))
    st = compiled_pass(jittered_box(seed=3), BOX, prm, switches(prm).forces)
    total = (st.mass[:, None] * st.a).sum(0)
    scale = (st.mass[:, None] * np.abs(st.a)).sum(0)
    # Antisymmetric pair terms cancel up to round-off: 1e-13 of the sum of magnitudes.
    assert np.all(np.abs(total) <= 1e-13 * scale), (total, scale)
    assert scale.min() > 0


def test_every_preset_and_integrator_runs_a_specialised_pass():
    """No combination falls back to a generic kernel: each switch tuple of the presets, under every
    integrator its density form allows, builds its own pass (one per distinct tuple)."""
    from sphsweep.core.integrators import INTEGRATORS

    seen = set()
    for name, integrator, mu in itertools.product(("wcsph", "paper"), INTEGRATORS, (0.0, 0.25)):
        model = get_model(name).with_(integrator=integrator)
        if integrator == "verlet" and model.density != "continuity":
            continue
        prm = params(model, dx=DX, mu=mu, domain=BOX, expected_speed=2.0)
        sw = switches(prm)
        assert sw.integrator == integrator
        seen.add(sw.forces)
    assert len(seen) >= 6


def test_artificial_viscosity_share_is_what_the_viscosity_leaves():
    """model.av_switch = viscous (terms/artificial_viscosity.py): α · max(0, 1 − ν/ν_AV) with
    ν_AV = α c0 ĥ / 8, written here from that definition; `none` keeps α; and params() applies it
    with the scene's c0 and ĥ = h/2 (water's α nearly whole, a Re = 100 vortex's none)."""
    alpha, c0, hs = 0.02, 30.0, 0.02
    nu_av = alpha * c0 * hs / 8.0
    for frac in (0.0, 0.25, 0.5, 0.999):
        got = artificial_viscosity.alpha_applied(alpha, 1, frac * nu_av, c0, hs)
        assert got == pytest.approx(alpha * (1.0 - frac), rel=1e-12, abs=1e-15)
    assert artificial_viscosity.alpha_applied(alpha, 1, 2.0 * nu_av, c0, hs) == 0.0
    assert artificial_viscosity.alpha_applied(alpha, 0, 2.0 * nu_av, c0, hs) == alpha
    model = get_model("wcsph").with_(av_switch="viscous")
    for mu in (1e-3, 0.25, 2.5):
        prm = params(model, dx=DX, mu=mu, domain=BOX, expected_speed=2.0)
        share = max(0.0, 1.0 - (mu / model.rho0) / (model.av_alpha * prm.c0 * (prm.h / 2) / 8))
        assert prm.av_alpha == pytest.approx(model.av_alpha * share, rel=1e-12, abs=1e-15)
        assert params(model.with_(av_switch="none"), dx=DX, mu=mu, domain=BOX,
                      expected_speed=2.0).av_alpha == model.av_alpha


@pytest.mark.parametrize("integrator", ["verlet", "leapfrog"])
def test_divergence_laplacian_routes_each_correction_to_its_pass(integrator):
    """model.operators = divergence_laplacian: the Laplacian is corrected where the accelerations
    are computed (the force pass) and the divergence where dρ/dt is (`verlet`'s rate pass, else the
    force pass too); with Müller's viscosity there is no Morris sum to correct and only the
    divergence is left. The tuples are the passes that test_force_pass.py holds to the twin."""
    codes = OPERATORS
    model = get_model("wcsph").with_(operators="divergence_laplacian", integrator=integrator)
    sw = switches(params(model, dx=DX, mu=0.25, domain=BOX, expected_speed=2.0))
    muller = switches(params(model.with_(viscosity="muller"), dx=DX, mu=0.25, domain=BOX, expected_speed=2.0))
    if integrator == "verlet":
        assert (sw.forces.corrected, sw.rate.corrected) == (codes["laplacian"], codes["divergence"])
        assert (muller.forces.corrected, muller.rate.corrected) == (0, codes["divergence"])
    else:
        assert sw.forces.corrected == codes["divergence_laplacian"] and sw.forces.continuity
        assert muller.forces.corrected == codes["divergence"]
