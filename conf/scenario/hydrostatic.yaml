# @package scenario
# Hydrostatic tank: water at rest, gravity eased in over `ramp`; SPH-interpolated pressure at
# probes against rho0 g (H - y). Lengths in L, times in sqrt(L/g).
name: hydrostatic
n_particles: 400     # fluid particles (20 x 20); sets the spacing unless `spacing` is given
spacing: null
depth: 0.5           # H / L
tank_width: 0.5      # / L
ramp: 1.0            # gravity eased in over this time
duration: 4.0
output_every: 0.05
