"""Equations of state p(ρ): the report's ideal gas and Tait's weakly compressible law.

ideal_gas (Müller et al. 2003; the report):  p = k (ρ − ρ0),            sound speed c = √k
tait (Monaghan 1994; Batchelor 1967):          p = (c0² ρ0 / γ) ((ρ/ρ0)^γ − 1), sound speed c0 at ρ0

Notes: for Tait take c0 ≈ 10 × the largest expected speed (dam break: 10 √(2 g H)); density then
varies by about 1 %. An optional clamp p ≥ 0 removes the tension that makes particles clump at a
free surface with Müller's kernels (tensile instability), at the price of no cohesion: a particle
whose continuity density fell below ρ0 then keeps the deficit (wcsph runs without it; models.py).
"""

import math

import numpy as np

import numba

from .jit import jit, pjit
from .params import EOS
from .state import FLUID

IDEAL_GAS = EOS["ideal_gas"]
TAIT = EOS["tait"]


@jit
def pressure(rho, prm):
    """p(ρ) (Pa) for one density (kg/m³), with the clamp if asked for."""
    if prm.eos == TAIT:
        r = rho / prm.rho0
        if prm.gamma == 7.0:
            # The usual exponent by multiplication: pow() was the costliest part of this pass.
            r2 = r * r
            rg = r2 * r2 * r2 * r
        else:
            rg = r**prm.gamma
        p = prm.c0 * prm.c0 * prm.rho0 / prm.gamma * (rg - 1.0)
    else:
        p = prm.k_gas * (rho - prm.rho0)
    if prm.clamp_pressure and p < 0.0:
        p = 0.0
    return p


@jit
def density(p, prm):
    """The inverse ρ(p) (kg/m³), used for wall particles whose pressure is extrapolated."""
    if prm.eos == TAIT:
        base = 1.0 + prm.gamma * p / (prm.c0 * prm.c0 * prm.rho0)
        # Beyond −c0²ρ0/γ Tait has no density; such tension is unphysical anyway.
        if base < 1e-3:
            base = 1e-3
        return prm.rho0 * base ** (1.0 / prm.gamma)
    rho = prm.rho0 + p / prm.k_gas
    return rho if rho > 1e-3 * prm.rho0 else 1e-3 * prm.rho0


@jit
def sound_speed(prm):
    """The sound speed of the EOS at rest density (m/s): c0 for Tait, √k for the ideal gas."""
    if prm.eos == TAIT:
        return prm.c0
    return math.sqrt(prm.k_gas)


@jit
def sound_speed_sq(rho, prm):
    """c² = dp/dρ at density ρ (m²/s²): Tait's c0² (ρ/ρ0)^(γ−1), the ideal gas's k."""
    if prm.eos == TAIT:
        return prm.c0 * prm.c0 * (rho / prm.rho0) ** (prm.gamma - 1.0)
    return prm.k_gas


@jit
def sound_speed_at(compression, prm):
    """The largest sound speed of the EOS in fluid compressed by up to `compression` = max (ρ − ρ0)/ρ0
    (m/s): Tait's c = √(dp/dρ) = c0 (ρ/ρ0)^((γ−1)/2), the ideal gas's √k (tension, ρ < ρ0, is
    slower than c0 and leaves the bound at c0)."""
    if prm.eos == TAIT:
        r = 1.0 + max(compression, 0.0)
        return prm.c0 * r ** (0.5 * (prm.gamma - 1.0))
    return math.sqrt(prm.k_gas)


@pjit
def update_pressure(rho, p, kind, active, prm):
    """p_i = p(ρ_i) for every active fluid particle (walls get theirs from boundary.py)."""
    for i in numba.prange(rho.shape[0]):
        if active[i] and kind[i] == FLUID:
            p[i] = pressure(rho[i], prm)


def density_np(p, prm):
    """The slow numpy twin of `density`: ρ (kg/m³) for pressures p (Pa), for setting up states."""
    p = np.asarray(p, dtype=float)
    if prm.eos == TAIT:
        base = np.maximum(1.0 + prm.gamma * p / (prm.c0**2 * prm.rho0), 1e-3)
        return prm.rho0 * base ** (1.0 / prm.gamma)
    return np.maximum(prm.rho0 + p / prm.k_gas, 1e-3 * prm.rho0)


def pressure_np(rho, prm):
    """The slow numpy twin of `pressure`, for tests."""
    rho = np.asarray(rho, dtype=float)
    if prm.eos == TAIT:
        p = prm.c0**2 * prm.rho0 / prm.gamma * ((rho / prm.rho0) ** prm.gamma - 1.0)
    else:
        p = prm.k_gas * (rho - prm.rho0)
    return np.maximum(p, 0.0) if prm.clamp_pressure else p


def column_pressure_np(y, p_floor, g, prm):
    """The pressure (Pa) at heights y (m) above the floor in a column of the EOS's fluid at rest
    under gravity g (m/s²) whose floor carries p_floor (Pa): dp/dy = −ρ(p) g integrated up from
    p(0) = p_floor. A column holding the mass of depth H at ρ0 has p_floor = ρ0 g H whatever its
    compression; it is denser below, so at height y it is lighter above than ρ0 g (H − y):

    tait:       φ = 1 + γ p / (c0² ρ0),  φ(y)^e = φ(0)^e − e γ g y / c0²,  e = 1 − 1/γ
    ideal_gas:  p(y) + k ρ0 = (p_floor + k ρ0) exp(−g y / k)

    (scenes/hydrostatic.py: wcsph's c0 = 10 √(2 g H) puts this 0.24 % of ρ0 g H under
    ρ0 g (H − y) just below the surface.) Above the column's surface (p = 0 there) the pressure
    is 0: no fluid, the atmosphere's gauge pressure.
    """
    y = np.asarray(y, dtype=float)
    if prm.eos == TAIT:
        e = 1.0 - 1.0 / prm.gamma
        phi0 = 1.0 + prm.gamma * p_floor / (prm.c0**2 * prm.rho0)
        phi_e = np.maximum(phi0**e - e * prm.gamma * g * y / prm.c0**2, 0.0)
        p = prm.c0**2 * prm.rho0 / prm.gamma * (phi_e ** (1.0 / e) - 1.0)
    else:
        k = prm.k_gas
        p = (p_floor + k * prm.rho0) * np.exp(-g * y / k) - k * prm.rho0
    return np.maximum(p, 0.0)

