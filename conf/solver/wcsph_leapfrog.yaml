# @package _global_
# wcsph with kick-drift-kick leapfrog, rho kicked beside V (the default before verlet): one
# neighbour pass a step instead of two, but forward Euler for the acoustic pair (V, rho), held
# only by delta-SPH and the artificial viscosity (sphsweep/core/integrators.py).
defaults:
  - override /model: wcsph
model:
  integrator: leapfrog
  # PySPH's CFL number: wcsph's 0.5 is verlet's; leapfrog's linear edge is 1.01 x 0.125
  # (docs/stability.md), so at 0.5 it would run past it. Even here, without the pressure clamp
  # (wcsph's default since f3c230c) martin_moyce at 1,568 particles diverges at t = 0.23 of 0.24 s (runaway
  # speed; docs/work-precision.md); leapfrog completes it with model.clamp_pressure=true or at
  # cfl 0.0625 (not at 0.1), measured.
  cfl: 0.125
