# @package _global_
# wcsph with kick-drift-kick leapfrog, rho kicked beside V (the default before verlet): one
# neighbour pass a step instead of two, but forward Euler for the acoustic pair (V, rho), held
# only by delta-SPH and the artificial viscosity (sphsweep/core/integrators.py).
defaults:
  - override /model: wcsph
model:
  integrator: leapfrog
  # PySPH's CFL number: wcsph's 0.25 is verlet's; leapfrog's linear edge is 1.01 x 0.125
  # (docs/stability.md), so at 0.25 it would run past it.
  cfl: 0.125
