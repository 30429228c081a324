# @package _global_
# The report's model as mended (models.py), safety 1.
defaults:
  - override /model: paper
