# @package scenario
# Poiseuille start-up flow between plates y = 0 and L, periodic in x, driven by a body force,
# against the series solution. The viscosity follows from `reynolds` unless given. Times in L^2/nu.
name: poiseuille
n_particles: 400     # 20 across; sets the spacing unless `spacing` is given
spacing: null
reynolds: 1.0        # u_max L / nu
speed: 0.1           # u_max in sqrt(gL)
duration: 1.0        # in L^2/nu
output_every: 0.01
