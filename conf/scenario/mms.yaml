# @package scenario
# Manufactured solution: a steady flow (periodic cells, or with walls=true a channel between
# no-slip plates) made an exact solution by a source term; the whole scheme's verification.
# Its parameters, defaults, units and ranges are written once, in sphsweep/scenes/mms.py
# (MmsParameters); `python -m sphsweep +scenario=mms --cfg job` prints them.
defaults:
  # its defaults, registered by sphsweep/app/config.py (register)
  - /scene_defaults/mms@_here_
