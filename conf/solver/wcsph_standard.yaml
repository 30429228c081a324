# @package _global_
# wcsph with the standard continuity divergence and the whole artificial viscosity
# (model.operators=standard, model.av_switch=none): wcsph's default until 2026-12-22. Taylor-Green's
# decay-rate error 49 / 85 / 30 % at 25^2 / 50^2 / 100^2 (the default: 1.9 / 0.86 / 0.11 %), the
# manufactured flows 1.6-2.5 x the default's error, the tank 0.522 % and Poiseuille 1.08 % (the
# default 0.536 % and 1.17 %) (docs/accuracy.md, "The corrected divergence by default").
defaults:
  - override /model: wcsph
model:
  operators: standard
  av_switch: none
  delta_hydrostatic: true  # delta-SPH as it was then (Molteni & Colagrossi's, less the hydrostatic part)
  delta_gradient: false
