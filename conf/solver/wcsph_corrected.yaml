# @package _global_
# wcsph for confined flows (no free surface impacts): the corrected operators in the bulk
# (sphsweep/core/terms/correction.py), particle shifting A = 8 (terms/shifting.py), and neither
# artificial viscosity nor delta-SPH, whose O(h) dissipation is the error that remains once the
# operators are consistent (docs/accuracy.md, "Corrected operators"). Taylor-Green 50 x 50:
# decay-rate error 0.0014 (wcsph: 2.83); the manufactured cells converge at order 1.9. Not for
# splashing free-surface flows: the Fig. 1 streams run away with the corrected operators.
defaults:
  - override /model: wcsph
model:
  operators: corrected
  shifting: 8.0
  av_alpha: 0.0
  delta: 0.0
