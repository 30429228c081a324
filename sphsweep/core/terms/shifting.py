"""Particle shifting (Lind et al. 2012; Skillen et al. 2013): each step the fluid is moved down the
gradient of its particle concentration, which keeps the particles from lining up along streamlines
and clumping at stagnation points (the Lagrangian lattice that a Taylor–Green vortex shears apart).

    ∇C_i = Σ_j (m_j/ρ_j) ∇W_ij  (1/m),   δr_i = −D ∇C_i,   D = A ĥ |v|max dt  (m²),   ĥ = h/2

applied after the step (integrators.shift), at most 0.1 dx a step, with the velocity carried along,
v_i += δr_i·∇v_i (Lind et al. 2012; ∇v_i = Σ_j V_j (v_j − v_i) ⊗ ∇W_ij, corrected by M_i⁻¹ of
terms/correction.py with the corrected operators), since a shift moves the particle, not the flow. Free surface: a particle whose
kernel support is not full, Σ_j (m_j/ρ_j) W_ij < 0.95 (j = i included; walls count, so a wall does
not make a surface), is not shifted, since ∇C there points into the fluid and the shift would push
the surface outward; nor is one with a neighbour whose support was cut (its kernel sum at the last
force evaluation, pa.shepard, below correction.BULK = 0.9), i.e. within a support of a surface,
where ∇C still points inward: shifted there, the tank at rest's layer under its surface was
pushed up, and its pressure a support below the surface read 0.54 % of ρ0 g H high at 40 × 40
(0.07 % without; docs/accuracy.md "No shift within a support of a free surface"). δ+-SPH (Sun et
al. 2017) keeps the tangential part of the shift there; along ∇C's own direction that part is
zero. D takes the fluid's largest speed, not each particle's own (Lind's and
Skillen's |v_i|): with the CFL step dt = C h/c0 it is A C Ma 2ĥ², δ+-SPH's CFL·Ma·(2ĥ)² at A = 2
(Sun et al. 2017), and it also shifts the slow particles at stagnation points, where a Lagrangian
lattice comes apart (Taylor–Green 100 × 100: decay-rate error 1.07 with |v_i| against 0.75 with |v|max
at A = 2, measured). Notes: 0 skips the term (and its kernel sum).
"""

import numpy as np

from ..jit import jit

# A kernel sum below this marks the free surface (Lind et al. 2012 use the divergence of x, ~2
# in the bulk; the Shepard sum is the same test in 2D and needs no second pass).
SURFACE = 0.95
# The most a particle is moved in one step, in particle spacings.
CAP = 0.1


@jit(inline="always")
def concentration_gradient(vol, gw, dx, dy):
    """(m_j/ρ_j) ∇W_ij as (x, y) (1/m) for the volume vol (m²) and ∇W_ij = gw x_ij."""
    return vol * gw * dx, vol * gw * dy


def concentration_gradient_np(mj, rhoj, grad):
    """The twin over pairs: (m_j/ρ_j) ∇W_ij (P, 2)."""
    return (mj / rhoj)[:, None] * grad


def velocity_gradient_np(mj, rhoj, vji, grad):
    """The twin over pairs: (m_j/ρ_j) (v_j − v_i) ⊗ ∇W_ij (P, 2, 2) (1/s), for vji = v_j − v_i."""
    return (mj / rhoj)[:, None, None] * np.einsum("pa,pb->pab", vji, grad)
