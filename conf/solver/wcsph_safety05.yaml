# @package _global_
# wcsph with half the adaptive time step.
defaults:
  - override /model: wcsph
model:
  safety: 0.5
