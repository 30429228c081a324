# @package _global_
# The report's Fig. 1: three scenes x two viscosities (500 particles each).
#   python -m sphsweep +experiment=fig1            (wcsph, the default model)
#   python -m sphsweep +experiment=fig1 model=paper
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      +scenario: dam,single_stream,multi_stream
      viscosity: 0.25,2.5
