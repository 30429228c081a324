"""Dam break: a water column of width a and height 2a against the left wall of a tank, released at t = 0.

About 3 s on 2 cores at the default 500 particles (wcsph), 1 min at 10,000.

Geometry in units of L: tank 1 wide with walls 3 high (a low-viscosity run-up jet at 500 particles climbs the far wall to 4–5 H and would otherwise fly out over the walls), column a = 0.25, H = 2a; times in
units of √(L/g). The surge front Z and the remaining column height at the back wall are tracked
(the Martin & Moyce 1952 quantities; validated in the martin_moyce scene).
"""

import math

import numpy as np

from ..core.models import Model
from .base import Case, estimated_spacing, lattice, size_estimate, spacing_for, tank_case

DEFAULTS = dict(
    n_particles=500,  # fluid particles (sets the spacing unless `spacing` is given)
    spacing=None,  # particle spacing (model length unit); overrides n_particles
    column_width=0.25,  # a / L
    column_height=0.5,  # H / L
    tank_width=1.0,  # / L
    duration=6.0,  # / √(L/g)
    output_every=0.05,  # / √(L/g)
)


def build(model: Model, mu: float, *, n_particles=500, spacing=None, column_width=0.25,
          column_height=0.5, tank_width=1.0, duration=6.0, output_every=0.05) -> Case:
    """The dam-break case for `model` at dynamic viscosity mu."""
    L = model.length_scale
    a, H, W = column_width * L, column_height * L, tank_width * L
    dx = spacing_for(n_particles, a * H, spacing, fit=a)
    H = dx * max(1, round(H / dx))
    fluid = lattice(0.0, a, 0.0, H, dx)
    depth = H - fluid[:, 1]
    ts = math.sqrt(L / model.gravity)
    return tank_case(
        "dam", model, mu, dx=dx, width=W, wall_height=3 * L, top=3 * L, fluid=fluid,
        fluid_depth=depth, pool=0, expected_speed=math.sqrt(2 * model.gravity * H),
        end_time=duration * ts, output_every=output_every * ts,
        info=dict(column_width=a, column_height=H,
                  front_scale=math.sqrt(2 * model.gravity / a)),
        diagnostics=("front", "column_height"),
    )


def size(model: Model, *, n_particles=500, spacing=None, column_width=0.25, column_height=0.5,
         tank_width=1.0, **_) -> dict:
    """The particles `build` will allocate (base.size_estimate), without building them."""
    L = model.length_scale
    a, H = column_width * L, column_height * L
    dx = estimated_spacing(n_particles, a * H, spacing)
    return size_estimate(dx, a, a * H / dx**2, (tank_width * L, 3 * L), model)
