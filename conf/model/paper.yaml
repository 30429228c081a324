# The report's Table 1 and Algorithm 1 (see sphsweep/core/models.py for each reinterpretation).
defaults:
  - model_schema   # sphsweep.app.config.ModelConfig: every field, typed, null = the preset's
  - _self_

name: paper
