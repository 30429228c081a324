# @package _global_
# Run time against error: the validation scenes x four spacings x solver variants (conf/solver/).
#   python -m sphsweep +experiment=work_precision            (then python -m sphsweep.bench.work_precision --collect DIR)
#   make bench                                               (this sweep, the scaling run, the figure and table)
# Lighter: +experiment=work_precision 'scenario.n_particles=100,400' '+solver=wcsph,paper'
defaults:
  - override /hydra/launcher: joblib
hydra:
  mode: MULTIRUN
  launcher:
    n_jobs: 2
  sweeper:
    params:
      +scenario: martin_moyce,taylor_green,hydrostatic
      # 6,400 (python -m sphsweep.bench.work_precision --full) is 7/8 of the full grid's run time.
      scenario.n_particles: 100,400,1600
      +solver: wcsph,wcsph_divergence,wcsph_standard,wcsph_safety05,wcsph_safety2,wcsph_spiky,wcsph_muller_pressure,wcsph_leapfrog,wcsph_symplectic,wcsph_h25,wcsph_noshift,wcsph_laplacian,wcsph_corrected,paper,paper_safety05,paper_report3d
recording: false
progress: false
snapshots: 1
