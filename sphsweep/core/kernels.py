"""Smoothing kernels W(r, h) of Müller et al. (2003) with support radius h, in 2D normalisation.

Each kernel set gives three coefficients that the compiled pair loops take as plain scalars:

    poly6 (density):          W(r)   = cw (h² − r²)³
    spiky (pressure force):   ∇W(r)  = cg (h − r)² r̂          (cg < 0: ∇W points from i to j)
    viscosity (Laplacian):    ∇²W(r) = cl (h − r)

`muller2d` holds the 2D constants, cw = 4/(π h⁸), cg = −30/(π h⁵), cl = 40/(π h⁵), with which each
kernel integrates to 1 over its disk (REFERENCES.md §2; tests/unit/test_kernels.py). `report3d` holds
the 3D constants that the report uses in 2D, 315/(64π h⁹), −45/(π h⁶), 45/(π h⁶), so that the report
can be run as printed and compared; they do not normalise in 2D.

Notes: pick h ≈ 2–2.5 particle spacings; below 1.5 the poly6 lattice sum is off by 4 % and more.
"""

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np


@dataclass(frozen=True)
class KernelSet:
    """A named triple of kernel coefficients as functions of h (support radius, m)."""

    name: str
    poly6: Callable[[float], float]
    spiky_grad: Callable[[float], float]
    visc_lap: Callable[[float], float]
    reference: str

    def coefficients(self, h: float) -> tuple[float, float, float]:
        """(cw, cg, cl) for support radius h: units m⁻⁸, m⁻⁵, m⁻⁵ in the 2D set."""
        return self.poly6(h), self.spiky_grad(h), self.visc_lap(h)

    # Slow, obvious numpy forms, used by the tests and the brute-force twins.
    def w(self, r, h):
        """poly6 W(r) for r (any shape, m); zero for r ≥ h."""
        r = np.asarray(r, dtype=float)
        return np.where(r < h, self.poly6(h) * np.clip(h * h - r * r, 0, None) ** 3, 0.0)

    def grad_w(self, xij, h):
        """spiky ∇W for separation vectors xij (…, 2), m; zero at r = 0 and for r ≥ h."""
        xij = np.asarray(xij, dtype=float)
        r = np.linalg.norm(xij, axis=-1)
        safe = np.where(r > 0, r, 1.0)
        mag = np.where((r < h) & (r > 0), self.spiky_grad(h) * (h - r) ** 2 / safe, 0.0)
        return xij * mag[..., None]

    def w_spiky(self, r, h):
        """The spiky kernel value W = cs (h − r)³ with cs = −cg/3 (its gradient is `grad_w`)."""
        r = np.asarray(r, dtype=float)
        return np.where(r < h, -self.spiky_grad(h) / 3.0 * np.clip(h - r, 0, None) ** 3, 0.0)

    def lap_w(self, r, h):
        """viscosity-kernel Laplacian ∇²W(r); zero for r ≥ h."""
        r = np.asarray(r, dtype=float)
        return np.where(r < h, self.visc_lap(h) * np.clip(h - r, 0, None), 0.0)


KERNELS: dict[str, KernelSet] = {
    "muller2d": KernelSet(
        "muller2d",
        poly6=lambda h: 4.0 / (math.pi * h**8),
        spiky_grad=lambda h: -30.0 / (math.pi * h**5),
        visc_lap=lambda h: 40.0 / (math.pi * h**5),
        reference="Müller, Charypar & Gross 2003, kernels renormalised for 2D",
    ),
    "report3d": KernelSet(
        "report3d",
        poly6=lambda h: 315.0 / (64.0 * math.pi * h**9),
        spiky_grad=lambda h: -45.0 / (math.pi * h**6),
        visc_lap=lambda h: 45.0 / (math.pi * h**6),
        reference="the report's printed constants: Müller et al. 2003's 3D ones, used in 2D",
    ),
}


def get_kernel(name: str) -> KernelSet:
    """The kernel set registered as `name`; unknown names fail with the list of known ones."""
    try:
        return KERNELS[name]
    except KeyError:
        raise ValueError(f"kernel: unknown value {name!r}; allowed: {sorted(KERNELS)}") from None


def lattice_mass(kernel: KernelSet, h: float, dx: float, rho0: float) -> float:
    """Particle mass (kg/m) that makes summation density exactly rho0 on a square lattice of spacing dx.

    ρ0 · dx² would do for a kernel that sums to 1 on the lattice; poly6 sums to 1.015 at h/dx = 2 and
    the 3D constants sum to nothing like 1, so the sum is taken explicitly.
    """
    n = int(math.ceil(h / dx)) + 1
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1))
    r = dx * np.hypot(i, j)
    return rho0 / float(kernel.w(r, h).sum())
