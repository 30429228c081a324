"""Manufactured solutions: the source term that makes a chosen steady flow an exact solution of the
weakly compressible equations, for verification (scenes/mms.py; Roache 2002; Negi & Ramachandran
2022, "How to train your solver").

A steady, divergence-free velocity from a stream function ψ, u = ∂ψ/∂y, v = −∂ψ/∂x, and a pressure
p = (P k / U) ψ that is constant along its streamlines. Then Dρ/Dt = ρ'(p) u·∇p = 0 and ∇·u = 0, so
the continuity equation holds with no source for ρ = ρ(p) (the EOS's inverse), and the momentum
equation needs

    S = (u·∇)u + ∇p/ρ(p) − ν ∇²u                                  (m/s², added to a_i)

Two flows on [0, L]², k = 2π/L, U (m/s), P (Pa):

    cells (FORCING 1, periodic in x and y):  ψ = (U/k) sin kx sin ky
        u = U sin kx cos ky,  v = −U cos kx sin ky,  p = P sin kx sin ky
    channel (FORCING 2, periodic in x, no-slip walls at y = 0 and L), b = π y / L:
        ψ = (U/k) sin kx sin² b
        u = (U/2) sin kx sin 2b,  v = −U cos kx sin² b,  p = P sin kx sin² b
      u = v = 0 and ∂p/∂y = 0 on both walls, so the walls' extrapolation (boundary.py) is exact there.

The compiled `source` is what the solver adds (rhs.py); the numpy `exact_np` and `source_np` are the
scene's reference and the test's.
"""

import math

import numpy as np

from ..jit import jit

FORCINGS = {"none": 0, "cells": 1, "channel": 2}


@jit(inline="always")
def fields(x, y, code, U, P, L):
    """u, v, p and the first and second derivatives the source needs, at (x, y): the tuple
    (u, v, p, ∂u/∂x, ∂u/∂y, ∂v/∂x, ∂v/∂y, ∇²u, ∇²v, ∂p/∂x, ∂p/∂y)."""
    k = 2.0 * math.pi / L
    sa = math.sin(k * x)
    ca = math.cos(k * x)
    if code == 1:
        sb = math.sin(k * y)
        cb = math.cos(k * y)
        u = U * sa * cb
        v = -U * ca * sb
        ux = U * k * ca * cb
        uy = -U * k * sa * sb
        vx = U * k * sa * sb
        vy = -U * k * ca * cb
        lu = -2.0 * k * k * u
        lv = -2.0 * k * k * v
        p = P * sa * sb
        px = P * k * ca * sb
        py = P * k * sa * cb
    else:
        q = math.pi / L
        s1 = math.sin(q * y)
        s2 = math.sin(2.0 * q * y)
        c2 = math.cos(2.0 * q * y)
        u = 0.5 * U * sa * s2
        v = -U * ca * s1 * s1
        ux = 0.5 * U * k * ca * s2
        uy = U * q * sa * c2
        vx = U * k * sa * s1 * s1
        vy = -U * q * ca * s2
        lu = -(k * k + 4.0 * q * q) * u
        lv = -k * k * v - 2.0 * q * q * U * ca * c2
        p = P * sa * s1 * s1
        px = P * k * ca * s1 * s1
        py = P * q * sa * s2
    return u, v, p, ux, uy, vx, vy, lu, lv, px, py


@jit(inline="always")
def source_of(f, nu, rho):
    """S = (u·∇)u + ∇p/ρ − ν∇²u (m/s²) from the `fields` tuple f, ρ = ρ(p) (kg/m³)."""
    u, v, p, ux, uy, vx, vy, lu, lv, px, py = f
    return (u * ux + v * uy + px / rho - nu * lu, u * vx + v * vy + py / rho - nu * lv)


@jit(inline="always")
def source(x, y, code, U, P, L, nu, rho):
    """S at (x, y) (m/s²) for the forcing `code`, ρ = ρ(p(x, y)) (kg/m³)."""
    return source_of(fields(x, y, code, U, P, L), nu, rho)


def exact_np(x: np.ndarray, code: int, U: float, P: float, L: float) -> tuple[np.ndarray, np.ndarray]:
    """The manufactured velocity (M, 2) (m/s) and pressure (M,) (Pa) at positions x (M, 2)."""
    k = 2 * np.pi / L
    a = k * x[:, 0]
    if code == FORCINGS["cells"]:
        b = k * x[:, 1]
        vel = np.stack([U * np.sin(a) * np.cos(b), -U * np.cos(a) * np.sin(b)], 1)
        return vel, P * np.sin(a) * np.sin(b)
    b = np.pi * x[:, 1] / L
    vel = np.stack([0.5 * U * np.sin(a) * np.sin(2 * b), -U * np.cos(a) * np.sin(b) ** 2], 1)
    return vel, P * np.sin(a) * np.sin(b) ** 2


def source_np(x: np.ndarray, code: int, U: float, P: float, L: float, nu: float, rho: np.ndarray,
              eps: float = 1e-4) -> np.ndarray:
    """S (M, 2) (m/s²) by central differences of `exact_np` (step eps L; second derivatives 10 eps
    L): the twin the compiled closed forms are tested against."""
    def vel(X):
        return exact_np(X, code, U, P, L)[0]

    def pres(X):
        return exact_np(X, code, U, P, L)[1]

    e = np.eye(2)
    d1 = eps * L
    d2 = 10 * eps * L
    grad_u = np.stack([(vel(x + d1 * e[b]) - vel(x - d1 * e[b])) / (2 * d1) for b in range(2)], -1)
    grad_p = np.stack([(pres(x + d1 * e[b]) - pres(x - d1 * e[b])) / (2 * d1) for b in range(2)], -1)
    lap = sum((vel(x + d2 * e[b]) - 2 * vel(x) + vel(x - d2 * e[b])) / d2**2 for b in range(2))
    u = vel(x)
    adv = np.einsum("mab,mb->ma", grad_u, u)
    return adv + grad_p / rho[:, None] - nu * lap
