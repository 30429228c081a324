# @package _global_
# The report's model with half the adaptive time step.
defaults:
  - override /model: paper
model:
  safety: 0.5
