# @package _global_
# wcsph without particle shifting (the default until issue 15 measured it on: A = 2, δ+-SPH's;
# terms/shifting.py): what shifting buys, and costs, beside the default.
defaults:
  - override /model: wcsph
model:
  shifting: 0.0
