# @package scenario
# Taylor-Green vortex on the periodic square [0, L]^2 against the exact decay. The viscosity
# follows from `reynolds` unless `viscosity` is given. Times in L/U.
name: taylor_green
n_particles: 2500    # 50 x 50; sets the spacing unless `spacing` is given
spacing: null
reynolds: 100.0      # U L / nu
speed: 0.1           # U in sqrt(gL)
duration: 1.0        # in L/U
output_every: 0.02
