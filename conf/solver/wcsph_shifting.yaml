# @package _global_
# wcsph with particle shifting (A = 2, δ+-SPH's; terms/shifting.py) and the standard operators:
# shifting alone, without the corrected gradients of wcsph_corrected.
defaults:
  - override /model: wcsph
model:
  shifting: 2.0
