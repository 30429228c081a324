# @package _global_
# wcsph with half the adaptive time step: CFL number 0.25 (2 x PySPH's; the default is 0.5).
defaults:
  - override /model: wcsph
model:
  safety: 0.5
