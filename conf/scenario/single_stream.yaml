# @package scenario
# One nozzle pours n_particles into the tank. Lengths in L, speed in sqrt(gL), times in sqrt(L/g).
name: single_stream
n_particles: 500
spacing: null
nozzle_x: 0.3
nozzle_y: 0.6
nozzle_width: 0.1
speed: 0.3
duration: 8.0
output_every: 0.05
