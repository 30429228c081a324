# @package _global_
# The report's model with its printed (3D) kernel constants.
defaults:
  - override /model: paper
model:
  kernel: report3d
