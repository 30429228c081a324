# @package _global_
# wcsph with the continuity's divergence corrected in the bulk away from walls and the artificial
# viscosity adding only what the fluid's own viscosity leaves (model.operators=divergence,
# model.av_switch=viscous; sphsweep/core/terms/correction.py, artificial_viscosity.py).
# Taylor-Green's decay-rate error 1.9 / 0.85 / 0.11 % at 25^2 / 50^2 / 100^2 (wcsph: 49 / 85 / 30 %),
# Martin & Moyce and the tank as wcsph, the manufactured flows 1.5-2.5 x better (docs/accuracy.md,
# "The corrected divergence and the artificial viscosity's share"). Not wcsph's default: the
# stability map at safety <= 1 lost one inviscid dam cell of 108 in each of two runs of it (at
# 2,000 particles, c0_factor 20 in one, 10 in the other: a splashed droplet's collapse, a rare
# event; docs/accuracy.md); all six Fig. 1 cases complete.
defaults:
  - override /model: wcsph
model:
  operators: divergence
  av_switch: viscous
