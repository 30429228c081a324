# @package _global_
# wcsph with symplectic Euler instead of Stormer-Verlet (rho kicked beside V, as in leapfrog).
defaults:
  - override /model: wcsph
model:
  integrator: symplectic_euler
  # PySPH's CFL number: wcsph's 0.5 is verlet's; symplectic_euler's linear edge is 1.01 x 0.125
  # (docs/stability.md), so at 0.5 it would run past it. Even here, without the pressure clamp
  # (wcsph's default since f3c230c) martin_moyce at 1,568 particles diverges at t = 0.18 of 0.24 s
  # (runaway speed; docs/work-precision.md); leapfrog, which fails the same case at 0.23 s,
  # completes it with model.clamp_pressure=true or at cfl 0.0625 (not at 0.1), measured.
  cfl: 0.125
