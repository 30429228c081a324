# @package _global_
# wcsph with Morris's viscous Laplacian corrected in the bulk (model.operators=laplacian;
# sphsweep/core/terms/correction.py), the pressure gradient and the continuity's divergence
# standard: the viscosity is the one asked for (the standard sum is 4.4 % short at h = 2.5 dx).
defaults:
  - override /model: wcsph
model:
  operators: laplacian
