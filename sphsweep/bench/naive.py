"""The report's loop written the naive way: dense O(N²) numpy, no neighbour search, no compilation.

It is the yardstick of the speed benchmark: the same physics as the `paper` model (summation
density, ideal gas, Müller pressure and viscosity, Algorithm 1, clamp-and-damp walls), every pair
computed whether or not it is within h.
"""

import numpy as np


def naive_paper_step(x, v, mass, prm, dt):
    """One step of Algorithm 1 on all N² pairs; x, v (N, 2) are updated in place."""
    h = prm.h
    x_prev = x.copy()
    x += dt * v + 0.5 * dt * dt * np.array([prm.gx, prm.gy])
    np.clip(x[:, 0], prm.xmin, prm.xmax, out=x[:, 0])
    np.clip(x[:, 1], prm.ymin, prm.ymax, out=x[:, 1])
    d = x[:, None, :] - x[None, :, :]
    r2 = (d**2).sum(-1)
    inside = r2 < h * h
    rho = (mass[None, :] * np.where(inside, prm.cw * (h * h - r2) ** 3, 0.0)).sum(1)
    p = prm.k_gas * (rho - prm.rho0)
    r = np.sqrt(r2)
    pair = inside & (r > 0)
    safe_r = np.where(pair, r, 1.0)
    grad = np.where(pair, prm.cg * (h - r) ** 2 / safe_r, 0.0)[..., None] * d
    fp = -(mass[None, :] * (p[:, None] + p[None, :]) / (2 * rho[:, None] * rho[None, :]))
    a = (fp[..., None] * grad).sum(1)
    lap = np.where(pair, prm.cl * (h - r), 0.0)
    a += prm.mu * ((mass[None, :] * lap / (rho[:, None] * rho[None, :]))[..., None]
                   * (v[None, :, :] - v[:, None, :])).sum(1)
    x += dt * dt * a
    v[:] = (x - x_prev) / dt
    return rho
