# @package _global_
# wcsph with Mueller's spiky gradient instead of Wendland's kernel.
defaults:
  - override /model: wcsph
model:
  kernel: muller2d
