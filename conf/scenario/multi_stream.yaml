# @package scenario
# Three nozzles at different places and start times share n_particles.
name: multi_stream
n_particles: 500
spacing: null
nozzle_x: [0.2, 0.5, 0.8]
nozzle_y: [0.6, 0.5, 0.7]
nozzle_width: 0.1
speed: 0.3
start: [0.0, 1.5, 3.0]
duration: 7.0
output_every: 0.05
