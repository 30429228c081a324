# SLURM through Hydra's submitit launcher: python -m sphsweep +experiment=fig1 hydra/launcher=slurm
# Set the partition (and account, if your site needs one) on the command line or here:
#   hydra.launcher.partition=compute hydra.launcher.additional_parameters.account=myproject
defaults:
  - submitit_slurm

timeout_min: 120        # per case
cpus_per_task: 2        # give the case as many numba threads: threads=2
tasks_per_node: 1
mem_gb: 4
nodes: 1
array_parallelism: 64   # at most this many cases at once
partition: null
