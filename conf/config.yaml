# sphsweep: one case = one scenario × one model × one viscosity (× any key you sweep).
# Pick a scenario with +scenario=dam|single_stream|multi_stream, or a validation scene
# +scenario=martin_moyce|hydrostatic|taylor_green|poiseuille (it is not in the defaults list,
# so `+scenario=...` works as written), or run a named sweep with +experiment=fig1.
defaults:
  - model: wcsph
  # Every key a scenario may have, null (a key left null is not given): registered from the scenes'
  # parameter dataclasses by sphsweep/app/config.py (register). Loaded here, and the scenario not in
  # this list, so that `+scenario=dam` works as written and `scenario.n_particles=2000` can be
  # overridden in a sweep over scenarios too (Hydra composes the sweep's own config before it
  # knows the scenario). The scenario files (conf/scenario/) fill in their defaults over it.
  - scenario_keys
  - _self_

viscosity: null      # dynamic viscosity mu: Pa s for wcsph, the report's units for paper; null: the
                     # scene's own (0.25 for the Fig. 1 scenes, water for martin_moyce, from
                     # scenario.reynolds for taylor_green and poiseuille)
recording: true      # write particles.rrd (Rerun)
record_every: 1      # log every k-th output frame to the recording
snapshots: 4         # particle snapshots kept in diagnostics.nc, evenly over the run
threads: 1           # numba threads per case (parallel sweeps: one per case is best)
overwrite: false     # rerun cases already completed with the same config (default: skip them)
progress: true       # a progress bar per case (off a terminal: a log line at most every 10 s)
inject_fault: none   # testing only: none | raise | diverge
expect_divergence: false  # a diverged case is a result, not a failure (+experiment=stability sets it)

hydra:
  help:
    # python -m sphsweep --help: scenes, models, experiments and every key with its units, read
    # from where each is defined (sphsweep/app/help.py); +scenario=NAME --help: that scene's keys.
    template: ${sphsweep_help:${scenario.name},${model.name}}
  run:
    dir: outputs/${now:%Y-%m-%d}/${now:%H-%M-%S}
  sweep:
    dir: outputs/multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    # The scenario, then every key set on the command line that changes results, values written
    # one way (sphsweep/app/main.py: case_name): viscosity=1 and viscosity=1.0 are one case, and
    # overwrite/progress/threads name nothing.
    subdir: ${scenario.name}/${sphsweep_case:${hydra:overrides.task}}
  job:
    config:
      override_dirname:
        kv_sep: "="
        item_sep: ","
        exclude_keys: [scenario, experiment]
  callbacks:
    # A single run's bad input refused before its output folder is made (none is left behind).
    refuse:
      _target_: sphsweep.app.callbacks.RefuseBadInput
    gather:
      _target_: sphsweep.app.callbacks.GatherOnMultirunEnd
