# @package _global_
# wcsph's default from 2026-12-22 to 2026-12-24: the continuity's divergence alone corrected
# (model.operators=divergence), Morris's Laplacian standard, delta-SPH as Molteni & Colagrossi's less
# the hydrostatic density difference (model.delta_hydrostatic). Its Taylor-Green agreement from the
# lattice (1.9 / 0.87 / 0.11 % at 25^2 / 50^2 / 100^2) owes much to Morris's 1.6 % viscosity
# shortfall cancelling the Laplacian-of-rho term's dissipation; Poiseuille 1.17 % at 20 across
# (docs/accuracy.md, "delta-SPH's gradient form by default").
defaults:
  - override /model: wcsph
model:
  operators: divergence
  delta_hydrostatic: true
  delta_gradient: false
