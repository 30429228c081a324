# @package _global_
# wcsph with Mueller's symmetric (p_i + p_j)/(2 rho_j) pressure force.
defaults:
  - override /model: wcsph
model:
  pressure: muller
