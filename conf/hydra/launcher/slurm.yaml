# SLURM through Hydra's submitit launcher: one job (an array task) a case, submitted by sbatch from
# the launching process, which waits for every case and then gathers sweep.nc itself.
#   python -m sphsweep +experiment=fig1 hydra/launcher=slurm hydra.launcher.partition=compute
# Every key is settable on the command line (hydra.launcher.<key>=...); the ones a site decides:
#   partition=NAME             null: the cluster's default partition (a site without one refuses the job)
#   account=NAME, qos=NAME     where the site bills and queues
#   timeout_min=MIN            sbatch --time; it must fit the partition's limit (`sinfo -o "%P %l"`), or
#                              the array waits in the queue for ever (squeue: PartitionTimeLimit), or,
#                              where the site sets EnforcePartLimits, sbatch refuses it at once
#   constraint=..., gres=..., exclude=...   as sbatch's options of those names
#   +hydra.launcher.additional_parameters.reservation=NAME   any other sbatch option (note the +)
#   'hydra.launcher.setup=["module load python"]'           lines run before the job starts
# The jobs run the launching interpreter (sys.executable) on the sweep folder, with the launching
# environment (sbatch's default --export=ALL: the sweep id, NUMBA_CACHE_DIR): the virtual environment,
# the checkout and hydra.sweep.dir must be on a file system the compute nodes share, and a site
# default of SBATCH_EXPORT=NONE must be overridden. Needs sacct (accounting) for submitit to notice a
# job that died; without it the launcher waits for each job's result file.
# Tested on a one-node SLURM started by tests/pipeline/test_slurm.py (make test-slurm).
defaults:
  - submitit_slurm

timeout_min: 60         # per case: a Fig. 1 case takes seconds; a dam of 20 000 particles, on one core,
                        # half an hour or more (its first 5 % took 80 s here): raise it for such cases
cpus_per_task: ${threads}  # one core per numba thread of a case: threads=4 asks for 4 (resolved once for
                        # the sweep: when threads itself is swept, set cpus_per_task to the largest)
tasks_per_node: 1       # one process a case (the solver is shared-memory; more tasks rerun it)
nodes: 1
mem_gb: 2               # per case: a dam of 500 and one of 20 000 particles both peak at 0.33 GB resident
                        # (GNU time, here); the rest is headroom for sites that enforce the limit
name: sphsweep          # the jobs' name in squeue
array_parallelism: 64   # at most this many cases at once
partition: null
max_num_timeout: 0      # a case that runs out of time is not resubmitted (it would start again from t = 0)
