"""Corrected operators in the bulk (model.operators = "corrected"): a pressure gradient exact for
linear fields and a viscous Laplacian exact for quadratic ones, on any particle arrangement;
model.operators = "laplacian" corrects the Laplacian alone (the momentum-form pressure gradient
and the continuity's divergence stay standard, so nothing here acts at an impact but viscosity);
model.operators = "divergence" (wcsph's default from 2026-12-22; "divergence_laplacian", the default
since 2026-12-24, corrects Morris's Laplacian beside it) the continuity's divergence alone,

    (∇·v)_i = tr(M_i⁻¹ Σ_j V_j (v_j − v_i) ⊗ ∇W_ij)           (exact for a linear velocity)

since the standard one is tr(∇v M_i) for a linear velocity: where the particles are strained apart
(M_i ≠ I, a Taylor–Green vortex's stagnation points) it reads a compression that is not there, and
the density it integrates drifts (Taylor–Green 50 × 50: +2.5 % in 0.25 L/U, and its decay-rate
error 0.854 with it against 0.0455, measured). The pressure gradient stays the momentum form.
It is corrected in the bulk (below, BULK), and not at a particle with a wall particle in its
support, nor where M_i is far from isotropic (ISO), nor where a neighbour's support was cut at the
last force evaluation (its Shepard sum, pa.shepard, below BULK): corrected next to the walls too, 7
of the stability map's 18 inviscid dam cells at safety ≤ 1 diverged (runaway speed, fluid through
a wall, compression; measured); with the wall and isotropy exclusions one inviscid cell of the 108
still did, in each of three runs a different one, each a splashed droplet's collapse. Corrected
right up to a free surface, the runup jet of the inviscid 2,000-particle dam at c0 = 10 × its
speed rose to 2.32 m at 6.4 m/s against the standard divergence's 1.57 m at 5.4 m/s, and shed the
droplets; kept a neighbour's support away from it, 1.47 m at 5.4 m/s, and the map held all 108
cells (docs/accuracy.md, "The corrected divergence by default").

    M_i = Σ_j V_j ∇W_ij ⊗ x_ji                       (dimensionless 2 × 2, symmetric; V = m/ρ, m²)
    ∇p_i = M_i⁻¹ Σ_j V_j (p_j − p_i) ∇W_ij           (Bonet & Lok 1999; Pa/m)
    a_i = −∇p_i / ρ_i                               (m/s²)
    (∇²v)_i = (2 / tr M_i) · Morris's sum            (Fatehi & Manzari 2011's renormalisation, scalar form)

Why: on a lattice at h = 2.5 dx, Σ_j V_j ∇W_ij ⊗ x_ji = 0.966 I for Wendland C2, so the standard
gradient and Morris's Laplacian are 3.4 % short however fine the spacing; M_i⁻¹ makes the
gradient of p = a·x exact and tr M_i / 2 is Morris's Laplacian of |x|²/2 over its exact value 2.
The difference form (p_j − p_i) has no force from a uniform pressure, so it has no tensile
instability where p < 0 (the δ+-SPH tensile-instability control, Sun et al. 2017, uses it there),
and it does not regularise the particles either: use it with particle shifting (terms/shifting.py).
It does not conserve momentum exactly (M_i⁻¹ differs between i and j); the error is that of the
gradient, second order in dx for smooth fields (Negi & Ramachandran 2022).

model.operators = "divergence_laplacian" corrects both the divergence (as above, with its exclusions)
and the Laplacian (in the whole bulk): docs/accuracy.md "The corrected divergence with the corrected
Laplacian" has its ladders (Poiseuille and the manufactured flows better, Taylor–Green worse).

The Laplacian alone (docs/accuracy.md "The corrected Laplacian alone"): Poiseuille's profile
error 4.1 → 0.21 % at 20 across, every Fig. 1 case stable, Taylor–Green and the manufactured flows
10–30 % worse (the standard sum's 4.4 % too little viscosity offset some excess dissipation).

Where the full set holds (measured, docs/accuracy.md "Corrected operators"): confined flows. With shifting
A = 8 and neither artificial viscosity nor δ-SPH (+solver=wcsph_corrected), Taylor–Green 50 × 50
has a decay-rate error of 0.0014 (standard operators: 2.83) and the manufactured cells converge at
order 1.5–2.3 (scenes/mms.py). Not at free-surface impacts: the Fig. 1 dam and streams at
μ = 0.25 Pa·s run away with it (t = 0.1–0.4 s), since two particles at one pressure no longer push
each other apart and a wall's pressure no longer holds a jet back; so wcsph's default stays
`standard`.

Free surface: where the kernel support is not full (the Shepard sum Σ_j V_j W_ij < BULK = 0.9; shifting
uses 0.95) M_i is ill-conditioned and the gradient of a field that stops at the surface is
not what holds a surface together; there the standard momentum form and Morris's sum are kept.
Walls count as neighbours (with their extrapolated pressure and ghost velocity), so a wall is not a
surface.
"""

import numpy as np

from ..jit import jit

# The kernel sum Σ_j V_j W_ij below which a particle is at a free surface for the corrected
# operators. Lower than shifting's 0.95: on a lattice jittered by ±0.1 dx (volumes dx²), 0.9 % of
# the bulk's particles fall under 0.95 (none under 0.92), and each one that falls back to the
# standard forms carries their error, which grows as 1/dx there (analysis/verification.py).
BULK = 0.9
# model.operators = "divergence": corrected only where det M_i > ISO (tr M_i / 2)², an eigenvalue
# ratio under ~10 (4r/(1 + r)² = 0.33 at r = 10.1). Taylor–Green's strained arrangement needs up
# to about that (at 0.75, a ratio of 3, its decay-rate error was 0.0996 at 50 × 50 against
# 0.0085); in a jet that strikes a pool M_i can be far more anisotropic, and one inviscid stream of
# the stability map ran into the compression guard at t = 2.23 s without this bound (measured).
ISO = 0.33


@jit(inline="always")
def moment(vol, gw, dx, dy):
    """The (xx, xy, yy) entries of V_j ∇W_ij ⊗ x_ji for ∇W_ij = gw x_ij, x_ij = (dx, dy) (m)."""
    c = -vol * gw
    return c * dx * dx, c * dx * dy, c * dy * dy


@jit(inline="always")
def pressure_difference(vol, dp, gw, dx, dy):
    """V_j (p_j − p_i) ∇W_ij as (x, y) (Pa/m) for dp = p_j − p_i (Pa)."""
    c = vol * dp * gw
    return c * dx, c * dy


@jit(inline="always")
def isotropic(mxx, mxy, myy):
    """Whether the symmetric M is near enough isotropic for the divergence alone: det M > ISO (tr M/2)²."""
    return (mxx * myy - mxy * mxy) > ISO * 0.25 * (mxx + myy) ** 2


@jit(inline="always")
def inverse(mxx, mxy, myy):
    """(xx, xy, yy) of M⁻¹ for the symmetric M, and whether M is invertible (det > 10⁻³ of tr²/4,
    its value at an isotropic support); the identity and False otherwise."""
    det = mxx * myy - mxy * mxy
    tr = mxx + myy
    if det > 1e-3 * 0.25 * tr * tr and tr > 0.0:
        inv = 1.0 / det
        return myy * inv, -mxy * inv, mxx * inv, True
    return 1.0, 0.0, 1.0, False


def moment_np(mj, rhoj, xij, grad):
    """The twin over pairs: V_j ∇W_ij ⊗ x_ji (P, 2, 2)."""
    return (mj / rhoj)[:, None, None] * np.einsum("pa,pb->pab", grad, -xij)


def pressure_difference_np(mj, rhoj, pi, pj, grad):
    """The twin over pairs: V_j (p_j − p_i) ∇W_ij (P, 2)."""
    return (mj / rhoj * (pj - pi))[:, None] * grad
