# @package _global_
# wcsph with symplectic Euler instead of kick-drift-kick leapfrog.
defaults:
  - override /model: wcsph
model:
  integrator: symplectic_euler
