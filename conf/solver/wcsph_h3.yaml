# @package _global_
# wcsph with a wider kernel, h = 3 dx (about 28 neighbours instead of 20).
defaults:
  - override /model: wcsph
model:
  h_over_dx: 3.0
