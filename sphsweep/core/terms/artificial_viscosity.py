"""Monaghan's (1992) artificial viscosity, a_i (m/s²), against impact splashes.

    a_i += −Σ_j m_j Π_ij ∇W_ij   for approaching pairs (v_ij·x_ij < 0),
    Π_ij = −α c0 μ_ij / ρ̄_ij,   μ_ij = ĥ v_ij·x_ij / (r² + 0.01 ĥ²),   ρ̄_ij = (ρ_i + ρ_j)/2,

with ĥ = h/2 the smoothing length (our h is the support radius) and c0 the sound speed. Walls are at
rest here (their stored velocity is the viscous term's ghost). Notes: α ≈ 0.01–0.1; 0 skips the term.

Its share (model.av_switch): in the continuum limit the term is a viscosity ν_AV = α c0 ĥ / 8 in 2D
(α c ĥ / (2(d + 2)) in d dimensions; Monaghan 2005, Rep. Prog. Phys. 68, 1703). With "viscous" it supplies only what the fluid's own
viscosity ν leaves of that, α_applied = α · max(0, 1 − ν/ν_AV) = max(0, α − 8ν/(c0 ĥ)): a fluid at
least that viscous is damped at the kernel scale by its own viscosity (all pairs, not only the
approaching ones), and the artificial term would only add to it. Water (ν = 10⁻⁶ m²/s) keeps 99 %
of α in Martin & Moyce; a Taylor–Green vortex at Re = 100 keeps none, where the term had been a 7.5 %
excess viscosity at 50 × 50 (docs/accuracy.md, "The corrected divergence and the artificial
viscosity's share").
"""

import numpy as np

from ..jit import jit
from ..params import AV_SWITCHES


def alpha_applied(alpha: float, switch: int, nu: float, c0: float, hs: float) -> float:
    """The α the pass applies for model α, the switch code (params.AV_SWITCHES: 0 all of α, 1 what
    the kinematic viscosity nu (m²/s) leaves), sound speed c0 (m/s) and smoothing length hs (m)."""
    if switch == AV_SWITCHES["none"] or alpha <= 0.0:
        return alpha
    return max(0.0, alpha - 8.0 * nu / (c0 * hs))


@jit(inline="always")
def monaghan(mj, vdx, r2, eta2, rhoi, rhoj, av_coef):
    """The factor f (m⁴/s²) added to the pressure factor (a_i += f ∇W_ij) for v_ij·x_ij = vdx (m²/s),
    r² (m²), η² = 0.01 ĥ² (m²), av_coef = α c0 ĥ (m²/s); 0 for receding pairs (a mask, no branch)."""
    vdn = vdx if vdx < 0.0 else 0.0
    return mj * av_coef * vdn / ((r2 + eta2) * 0.5 * (rhoi + rhoj))


def monaghan_np(mj, vij, xij, rhoi, rhoj, alpha, c0, h, grad):
    """The twin over pairs: a_i contributions (P, 2); vij, xij, grad (P, 2)."""
    hs = 0.5 * h
    vdx = np.einsum("pk,pk->p", vij, xij)
    r2 = np.einsum("pk,pk->p", xij, xij)
    mu_ij = hs * np.minimum(vdx, 0.0) / (r2 + 0.01 * hs * hs)
    pi_ij = -alpha * c0 * mu_ij / (0.5 * (rhoi + rhoj))
    return (-mj * pi_ij)[:, None] * grad
