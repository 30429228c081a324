"""δ-SPH density diffusion (Molteni & Colagrossi 2009), added to the continuity equation (kg/m³/s).

    dρ_i/dt += δ h c0 Σ_j (m_j/ρ_j) ψ_ij·∇W_ij,    ψ_ij = 2 (ρ_j − ρ_i − ρ^H_ij) x_ji / r²

over fluid neighbours only. With Wendland's kernel x·∇W/r² = gw is finite at r → 0 and the exact
form is used; with Müller's spiky, whose ∇W/r is singular there, r² + 0.01 ĥ² (ĥ = h/2). Notes:
δ = 0.1 is the usual value; 0 skips the term. It damps the acoustic noise of the continuity form.

ρ^H_ij (model.delta_hydrostatic; 0 without it): the density difference ρ_j − ρ_i of fluid at rest
under gravity g, −ρ_i (g·x_ij) / c_i² to first order in x_ij = x_i − x_j (dρ = dp / c², dp =
−ρ g·x_ij), c_i the EOS's sound speed at ρ_i (Tait: c0 (ρ_i/ρ0)^((γ−1)/2); ideal gas: √k), both
taken at ρ0 where ρ_i < ρ0 (`hydrostatic_factor`: why). Why:
Molteni & Colagrossi's ψ is a Laplacian of ρ, zero for the column's linear density in a full
support but not where the support is cut (the floor, whose walls are no neighbours here, and the
surface), so it diffuses the hydrostatic gradient away and a tank at rest loses pressure at its
floor over time (hydrostatic tank, 20 × 20 at h = 2.5 dx, 16 √(L/g): 7.7 % of ρ0 g H at the deepest probe;
0.1 → 0 makes it 2.1 %). Subtracting the hydrostatic part (Fourtakis, Stansby, Rogers & Lind
2019, who take it relative to ρ0 at zero pressure; here relative to particle i's own state) leaves
ψ_ij = 0 pair by pair in a column at rest, wherever the support is cut.

The gradient form (model.delta_gradient; Antuono, Colagrossi, Marrone & Molteni 2010, Comput. Phys.
Commun. 181, 532, their δ-SPH proper):

    ψ_ij = 2 (ρ_j − ρ_i) x_ji / r² − (⟨∇ρ⟩_i + ⟨∇ρ⟩_j),  ⟨∇ρ⟩_i = L_i Σ_j V_j (ρ_j − ρ_i) ∇W_ij,
    L_i = (Σ_j V_j ∇W_ij ⊗ x_ji)⁻¹,

both sums over fluid neighbours (those of ψ). For a linear ρ the renormalised gradient is exact and
ψ_ij·∇W_ij = 0 pair by pair, wherever the support is cut: the column at rest keeps its density as
with ρ^H (which must then be off), and for a smooth ρ the term is a fourth-derivative diffusion
instead of Molteni & Colagrossi's ∇²ρ. Why: the ∇²ρ term dissipates a flow's kinetic energy through
its pressure field (Taylor–Green at Re = 100 from a jittered start, 50 × 50, divergence_laplacian:
its decay-rate error 0.94 % with the ∇²ρ term, 0.15 % with this one, 0.15 % without δ-SPH).
The gradients are those of the last rate evaluation (pa.grad_rho, written by the same pass), so
that one pair pass computes the term: a step behind, as the step moves ρ by under 1 % of its range.
Where L_i is not defined (a few scattered neighbours: correction.inverse), ⟨∇ρ⟩_i = 0.

The pair's term is limited to between 0 and Molteni & Colagrossi's alone (the ratio of the
two, clipped to [0, 1]): no pair diffuses backwards, nor more than without the gradients. Measured:
without the limit the stability map's dam at 2,000 particles, μ = 10 Pa·s, c0_factor 20, safety 1
diverged (compression, t = 0.67 s) where the rest of the dam's 36 cells held; with it it runs to the
end, and Taylor–Green's errors move by under 0.1 point (−0.31 / +0.15 / +0.37 % at 25² / 50² / 100²
before, −0.23 / +0.17 / +0.37 % with it).

A pair takes the gradients only when both particles' supports were whole at the last force pass
(Shepard sum ≥ FULL_SUPPORT), and the hydrostatic difference ρ^H_ij otherwise: a column at rest is
then left alone everywhere, and the gradients are not used where a cut support makes L_i amplify
the noise of a splash. Measured (the stability map's inviscid dam at 2,000 particles, safety 1,
c0_factor 5 and 10): the gradients in every pair diverged (compression) at t = 0.71 and 0.91 s, and
in six of the map's first 34 cells; with them only where the Shepard sum was ≥ correction.BULK
(0.9), at t = 1.29 and 1.59 s; at ≥ 0.98 both ran to the end, and Taylor–Green (no free surface)
read the same to 3 digits.
"""

import numpy as np

# The Shepard sum at and above which a support counts as whole for the gradient form (module doc).
FULL_SUPPORT = 0.98

from ..eos import sound_speed_sq
from ..jit import jit
from .correction import moment_np


@jit(inline="always")
def molteni_colagrossi(fj, vol, rhoi, rhoj, gw, r2, eta2, wendland):
    """(m_j/ρ_j) ψ_ij·∇W_ij (kg/m³) before the factor δ h c0 (m²/s): fj = 1 for a fluid neighbour,
    0 for a wall; vol = m_j/ρ_j; η² = 0.01 ĥ² (m²)."""
    if wendland:
        return fj * vol * (-2.0 * (rhoj - rhoi)) * gw
    return fj * vol * (-2.0 * (rhoj - rhoi) / (r2 + eta2)) * gw * r2


@jit(inline="always")
def hydrostatic_factor(rhoi, prm):
    """ρ_i / c_i² (s²/m²): ρ^H_ij = −(ρ_i / c_i²) (g·x_ij) (module docstring), taken at ρ0 for fluid
    thinner than ρ0. The pass calls it only when compiled with model.delta_hydrostatic or
    model.delta_gradient (passes.DIFFUSION_HYDROSTATIC, DIFFUSION_GRADIENT: the pairs that do not
    take the gradients).

    Why the floor at ρ0: Tait's ρ/c² = (ρ0/c0²)(ρ/ρ0)^(2−γ) grows without bound as fluid thins
    (×412 at 0.3 ρ0), and thinned fluid (a stream's detaching tail, spray; 0.3–0.5 ρ0 under the
    continuity form) is no column at rest. The unbounded factor fed itself: a thinner particle got
    a larger "hydrostatic" difference, whose diffusion thinned it further, until its density left
    the compression guard in one step (the single stream with +solver=wcsph_leapfrog and
    model.clamp_pressure=true: (ρ − ρ0)/ρ0 from +0.02 to 1e8 between t = 1.510 and 1.516 s, at a
    particle of the tail with 2 neighbours). A compressed column (ρ ≥ ρ0) is unchanged."""
    r = rhoi if rhoi > prm.rho0 else prm.rho0
    return r / sound_speed_sq(r, prm)


def molteni_colagrossi_np(mj, rhoi, rhoj, xij, grad, h, exact, rho_h=0.0):
    """The twin over pairs (P,), before δ h c0; exact: the /r² form (Wendland), else r² + 0.01 ĥ²;
    rho_h: ρ^H_ij (P,) or 0."""
    hs = 0.5 * h
    r2 = np.einsum("pk,pk->p", xij, xij)
    denom = r2 if exact else r2 + 0.01 * hs * hs
    psi = 2 * (rhoj - rhoi - rho_h)[:, None] * (-xij) / denom[:, None]
    return mj / rhoj * np.einsum("pk,pk->p", psi, grad)


def renormalised_gradient_np(n, i, mj, rhoi, rhoj, xij, grad):
    """(N, 2) ⟨∇ρ⟩_i = L_i Σ_j V_j (ρ_j − ρ_i) ∇W_ij over the pairs given (the fluid ones), 0 where
    L_i is not defined (det ≤ 10⁻³ tr²/4, as correction.inverse)."""
    vol = mj / rhoj
    mom = np.zeros((n, 2, 2))
    np.add.at(mom, i, moment_np(mj, rhoj, xij, grad))
    raw = np.zeros((n, 2))
    np.add.at(raw, i, (vol * (rhoj - rhoi))[:, None] * grad)
    tr = np.trace(mom, axis1=1, axis2=2)
    ok = (np.linalg.det(mom) > 1e-3 * 0.25 * tr**2) & (tr > 0)
    inv = np.linalg.inv(np.where(ok[:, None, None], mom, np.eye(2)))
    return np.where(ok[:, None], np.einsum("nab,nb->na", inv, raw), 0.0)


def gradient_ratio_np(rhoi, rhoj, xij, grad_i, grad_j, both):
    """The twin of the gradient form's factor on `molteni_colagrossi_np`'s pair over pairs (P,):
    (2 (ρ_j − ρ_i) + (⟨∇ρ⟩_i + ⟨∇ρ⟩_j)·x_ij) / (2 (ρ_j − ρ_i)) where `both` (P,) bool, clipped
    to [0, 1]; 1 elsewhere. rhoj: ρ_j less ρ^H_ij where it is taken out; grad_i, grad_j (P, 2)."""
    fd = 2 * (rhoj - rhoi)
    corr = np.where(both, np.einsum("pk,pk->p", grad_i + grad_j, xij), 0.0)
    ratio = (fd + corr) / np.where(fd != 0, fd, 1.0)
    return np.clip(ratio, 0.0, 1.0)
