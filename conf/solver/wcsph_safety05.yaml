# @package _global_
# wcsph with half the adaptive time step: CFL number 0.1875 (1.5 x PySPH's; the default is 0.375).
defaults:
  - override /model: wcsph
model:
  safety: 0.5
