# @package _global_
# wcsph with symplectic Euler instead of Stormer-Verlet (rho kicked beside V, as in leapfrog).
defaults:
  - override /model: wcsph
model:
  integrator: symplectic_euler
  # PySPH's CFL number: wcsph's 0.25 is verlet's; symplectic_euler's linear edge is 1.01 x 0.125
  # (docs/stability.md), so at 0.25 it would run past it.
  cfl: 0.125
