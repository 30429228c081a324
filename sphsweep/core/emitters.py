"""Emitters: nozzles that activate particles from an inactive pool at a set rate and speed.

A nozzle of width w at point x_e pours along unit direction d at speed U: every dx/U seconds it
activates one row of ⌊w/dx⌋ particles across the nozzle, spaced dx, moving at U d, until its count
is spent. Rows land exactly dx apart whatever the time step, because each row is advanced from its
due time to the present. Scenes without emitters pass an empty table and pay nothing.
"""

import numpy as np

from .jit import jit
from .state import FLUID

# Columns of the emitter table (n_emitters, N_COLUMNS) float64.
EX, EY, EDX, EDY, ESPEED, EWIDTH, ESTART, ENEXT, EREMAIN, ESPACING, EENERGY = range(11)
N_COLUMNS = 11  # EENERGY: mechanical energy brought in so far (J/m), for the energy guard


def emitter_table(emitters) -> np.ndarray:
    """Pack emitter descriptions (dicts with x, y, dir, speed, width, start, count, spacing) into a table."""
    table = np.zeros((len(emitters), N_COLUMNS))
    for row, e in zip(table, emitters):
        d = np.asarray(e["dir"], dtype=float)
        d = d / np.linalg.norm(d)
        row[[EX, EY]] = e["x"], e["y"]
        row[[EDX, EDY]] = d
        row[ESPEED] = e["speed"]
        row[EWIDTH] = e["width"]
        row[ESTART] = row[ENEXT] = e["start"]
        row[EREMAIN] = e["count"]
        row[ESPACING] = e["spacing"]
    return table


@jit
def emit(pa, table, t, prm):
    """Activate every row that is due by time t (s); returns how many particles were activated."""
    x, v, a, rho, drho, p, kind, active = pa.x, pa.v, pa.a, pa.rho, pa.drho, pa.p, pa.kind, pa.active
    n = x.shape[0]
    cursor = 0
    activated = 0
    for e in range(table.shape[0]):
        dx = table[e, ESPACING]
        speed = table[e, ESPEED]
        n_across = max(1, int(table[e, EWIDTH] / dx + 1e-9))
        nx = -table[e, EDY]
        ny = table[e, EDX]
        while table[e, EREMAIN] > 0 and t >= table[e, ENEXT]:
            travel = speed * (t - table[e, ENEXT])
            for q in range(n_across):
                if table[e, EREMAIN] <= 0:
                    break
                while cursor < n and (active[cursor] or kind[cursor] != FLUID):
                    cursor += 1
                if cursor >= n:
                    table[e, EREMAIN] = 0
                    break
                off = (q - 0.5 * (n_across - 1)) * dx
                x[cursor, 0] = table[e, EX] + nx * off + table[e, EDX] * travel
                x[cursor, 1] = table[e, EY] + ny * off + table[e, EDY] * travel
                v[cursor, 0] = speed * table[e, EDX]
                v[cursor, 1] = speed * table[e, EDY]
                a[cursor, 0] = prm.gx
                a[cursor, 1] = prm.gy
                rho[cursor] = prm.rho0
                drho[cursor] = 0.0
                p[cursor] = 0.0
                active[cursor] = True
                table[e, EENERGY] += pa.mass[cursor] * (
                    0.5 * speed * speed
                    - prm.gx * (x[cursor, 0] - prm.xmin) - prm.gy * (x[cursor, 1] - prm.ymin))
                table[e, EREMAIN] -= 1
                activated += 1
            table[e, ENEXT] += dx / speed
    return activated
