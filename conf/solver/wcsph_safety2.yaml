# @package _global_
# wcsph with twice the adaptive time step (CFL number 1.0, eight times PySPH's): past the edge the
# stability map finds (docs/stability.md), the next step up on the work-precision front
# (docs/work-precision.md).
defaults:
  - override /model: wcsph
model:
  safety: 2.0
