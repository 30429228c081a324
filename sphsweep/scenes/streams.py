"""Falling streams: nozzles near the top of a tank pour fluid that falls and pools.

single_stream: one nozzle; about 5 s on 2 cores at the default 500 particles (wcsph).
multi_stream: three nozzles at different places and start times; about 5 s likewise.

Geometry in units of L (tank 1 wide, walls 3 high), speeds in √(gL), times in √(L/g).
Every scene here emits `n_particles` in all; the spacing is that of the same fluid area as the dam
(0.125 L²), so the three Fig. 1 scenes share one resolution.
"""

import math

import numpy as np

from ..core.models import Model
from .base import Case, estimated_spacing, size_estimate, spacing_for, tank_case

FLUID_AREA = 0.125  # / L², as the dam's column

SINGLE_DEFAULTS = dict(n_particles=500, spacing=None, nozzle_x=0.3, nozzle_y=0.6,
                       nozzle_width=0.1, speed=0.3, duration=8.0, output_every=0.05)
MULTI_DEFAULTS = dict(n_particles=500, spacing=None, nozzle_x=(0.2, 0.5, 0.8),
                      nozzle_y=(0.6, 0.5, 0.7), nozzle_width=0.1, speed=0.3,
                      start=(0.0, 1.5, 3.0), duration=7.0, output_every=0.05)


def _build(scene: str, model: Model, mu: float, *, n_particles, spacing, xs, ys, starts,
           nozzle_width, speed, duration, output_every) -> Case:
    L, g = model.length_scale, model.gravity
    ts = math.sqrt(L / g)
    us = math.sqrt(g * L)
    dx = spacing_for(n_particles, FLUID_AREA * L * L, spacing, fit=L)
    n = len(xs)
    counts = [n_particles // n + (1 if k < n_particles % n else 0) for k in range(n)]
    width = max(nozzle_width * L, dx)
    emitters = [dict(x=x * L, y=y * L, dir=(0.0, -1.0), speed=speed * us, width=width,
                     start=s * ts, count=c) for x, y, s, c in zip(xs, ys, starts, counts)]
    drop = max(ys) * L
    expected = math.sqrt((speed * us) ** 2 + 2 * g * drop)
    return tank_case(
        scene, model, mu, dx=dx, width=L, wall_height=3 * L, top=3 * L,
        fluid=np.zeros((0, 2)), fluid_depth=None, pool=n_particles, expected_speed=expected,
        end_time=duration * ts, output_every=output_every * ts, emitters=emitters,
        info=dict(n_emitters=n, nozzle_width=width, stream_speed=speed * us),
        diagnostics=("pool_height",),
    )


def build_single(model: Model, mu: float, *, n_particles=500, spacing=None, nozzle_x=0.3,
                 nozzle_y=0.6, nozzle_width=0.1, speed=0.3, duration=8.0,
                 output_every=0.05) -> Case:
    """One stream from (nozzle_x, nozzle_y)."""
    return _build("single_stream", model, mu, n_particles=n_particles, spacing=spacing,
                  xs=(nozzle_x,), ys=(nozzle_y,), starts=(0.0,), nozzle_width=nozzle_width,
                  speed=speed, duration=duration, output_every=output_every)


def build_multi(model: Model, mu: float, *, n_particles=500, spacing=None,
                nozzle_x=(0.2, 0.5, 0.8), nozzle_y=(0.6, 0.5, 0.7), nozzle_width=0.1,
                speed=0.3, start=(0.0, 1.5, 3.0), duration=7.0, output_every=0.05) -> Case:
    """Several streams, one per entry of nozzle_x / nozzle_y / start."""
    if not len(nozzle_x) == len(nozzle_y) == len(start):
        raise ValueError(f"nozzle_x, nozzle_y, start: need equal lengths, got "
                         f"{len(nozzle_x)}, {len(nozzle_y)}, {len(start)}")
    return _build("multi_stream", model, mu, n_particles=n_particles, spacing=spacing,
                  xs=tuple(nozzle_x), ys=tuple(nozzle_y), starts=tuple(start),
                  nozzle_width=nozzle_width, speed=speed, duration=duration,
                  output_every=output_every)


def size(model: Model, *, n_particles=500, spacing=None, **_) -> dict:
    """The particles `build_single` or `build_multi` will allocate (base.size_estimate)."""
    L = model.length_scale
    dx = estimated_spacing(n_particles, FLUID_AREA * L * L, spacing)
    return size_estimate(dx, L, n_particles, (L, 3 * L), model)
