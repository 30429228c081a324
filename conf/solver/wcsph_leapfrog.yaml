# @package _global_
# wcsph with kick-drift-kick leapfrog, rho kicked beside V (the default before verlet): one
# neighbour pass a step instead of two, but forward Euler for the acoustic pair (V, rho), held
# only by delta-SPH and the artificial viscosity (sphsweep/core/integrators.py).
defaults:
  - override /model: wcsph
model:
  integrator: leapfrog
  # delta-SPH as Molteni & Colagrossi wrote it, less the hydrostatic difference (wcsph's default
  # before 2026-12-24): with the gradient form (wcsph's default since), whose gradients are a step
  # behind, the linear edge of a kick-drift scheme falls to CFL 0.040 (analysis/stability_theory.py),
  # and a periodic box at rest seeded with noise diverged within 2000 steps at CFL 0.125
  # (docs/stability.md, "The linear analysis with delta-SPH's gradient form").
  delta_gradient: false
  delta_hydrostatic: true
  # The pressure clamp p >= 0 (wcsph's default has none since f3c230c): without it every Fig. 1
  # case diverges under a kick-drift scheme (the streams by t = 0.08-0.26 s, the dams at 0.52-0.76 s;
  # tension in the thinned stream, which the scheme's forward-Euler acoustic pair does not hold);
  # with it, and delta-SPH's hydrostatic difference taken at rho0 in thinned fluid (dabd302), all
  # six complete (2026-12-25, docs/stability.md "The kick-drift presets on Fig. 1"). Taylor-Green
  # turns it off itself (a closed flow).
  clamp_pressure: true
  # PySPH's CFL number is 0.125; wcsph's 0.5 is verlet's. The linear edge here is CFL 0.122
  # (h = 3 dx, Wendland, delta = 0.1, alpha = 0.02), so 0.12 is within it.
  # At 0.125 (before 2026-12-25), without the pressure clamp
  # (wcsph's default since f3c230c) martin_moyce at 1,568 particles diverges at t = 0.23 of 0.24 s (runaway
  # speed; docs/work-precision.md); leapfrog completes it with model.clamp_pressure=true or at
  # cfl 0.0625 (not at 0.1), measured.
  cfl: 0.12
