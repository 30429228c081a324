# @package scenario
# Martin & Moyce (1952) dam break: column a x 2a in a dry tank 6a long, water (viscosity: 1e-3
# Pa s unless given). Front Z/a against their data (sphsweep/data/). Times in T = t sqrt(2g/a).
name: martin_moyce
n_particles: 2000    # fluid particles in the column; sets the spacing unless `spacing` is given
spacing: null        # particle spacing in the model's length unit (overrides n_particles)
column_width: 0.05715  # a / L (their 2.25 in, with L = 1 m for wcsph)
tank_length: 6.0     # / a
duration: 4.4        # in T
output_every: 0.05   # in T
