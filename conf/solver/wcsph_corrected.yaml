# @package _global_
# wcsph for confined flows (no free surface impacts): the corrected operators in the bulk
# (sphsweep/core/terms/correction.py), particle shifting A = 8 (terms/shifting.py), and neither
# artificial viscosity nor delta-SPH, whose O(h) dissipation is the error that remains once the
# operators are consistent (docs/accuracy.md, "Corrected operators"). Taylor-Green 50 x 50:
# decay-rate error 0.0014 (wcsph: 2.83); the manufactured cells converge at order 1.9. Not for
# splashing free-surface flows: the Fig. 1 streams run away with the corrected operators, and
# so does the hydrostatic tank at rest, after 4.7-7.4 sqrt(L/g) (docs/work-precision.md, df83e2a).
defaults:
  - override /model: wcsph
model:
  operators: corrected
  shifting: 8.0
  av_alpha: 0.0
  delta: 0.0
  # Half wcsph's step: without AV and delta-SPH nothing damps the acoustic noise, and the
  # manufactured cells (tests/unit/test_verification.py, 20^2 / 40^2 / 80^2) lose their order
  # at wcsph's CFL 0.5: velocity L1 error 5.0 / 3.0 % there, 1.26 / 0.43 / 0.26 % at 0.375,
  # 1.33 / 0.42 / 0.155 % at 0.25 (orders 1.67, 1.43; measured 2026-12-15).
  cfl: 0.25
