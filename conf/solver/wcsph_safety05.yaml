# @package _global_
# wcsph with half the adaptive time step: CFL number 0.125, PySPH's, the default before issue 16.
defaults:
  - override /model: wcsph
model:
  safety: 0.5
