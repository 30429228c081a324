# @package _global_
# wcsph with the narrower kernel it had until h = 3 dx became the default: h = 2.5 dx (about 20
# neighbours instead of 28; docs/accuracy.md "h = 3 dx by default").
defaults:
  - override /model: wcsph
model:
  h_over_dx: 2.5
