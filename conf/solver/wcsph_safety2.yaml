# @package _global_
# wcsph with twice the adaptive time step (CFL number 0.5, four times PySPH's): the next step up
# from the default on the work-precision front (docs/work-precision.md).
defaults:
  - override /model: wcsph
model:
  safety: 2.0
