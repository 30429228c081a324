# @package scenario
# Dam break: column a x 2a against the left wall. Lengths in units of L (model.length_scale:
# 1 m for wcsph, the report's width 5 for paper), times in units of sqrt(L/g).
name: dam
n_particles: 500     # fluid particles; sets the spacing unless `spacing` is given
spacing: null        # particle spacing in the model's length unit (overrides n_particles)
column_width: 0.25
column_height: 0.5
tank_width: 1.0
duration: 6.0
output_every: 0.05
