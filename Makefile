# sphsweep: every target makes its own environment from a bare machine (Python ≥ 3.11 on PATH).
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
OUT ?= outputs/fig1
# The test targets' pytest workers (pytest-xdist), one per core of the 2-core CI machine. Each test
# module runs whole on one worker (--dist loadfile): its module-scoped fixtures (a sweep, a
# recording) run once, and the numba specialisations its tests compile are compiled by one worker.
TEST_JOBS ?= 2
XDIST := -n $(TEST_JOBS) --dist loadfile

.PHONY: venv test test-slow test-slurm validate accuracy fig1 stress bench bench-speed bench-neighbours clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test]"
	touch $(STAMP)

venv: $(STAMP)

## test: create the environment, install, run the default test suite (under 10 min on 2 cores)
test: $(STAMP)
	$(PY) -m pytest $(XDIST)

## test-slurm: the SLURM preset on a one-node SLURM this machine starts (tests/pipeline/test_slurm.py).
##   Needs root and, when SLURM is missing, apt-get (Debian/Ubuntu): it installs slurmctld, slurmd,
##   slurm-client and munge. The daemons run from a temporary folder on ports of their own.
SLURM_TOOLS := munged slurmctld slurmd sbatch sinfo scontrol
test-slurm: $(STAMP)
	@[ "$$(id -u)" = 0 ] || { echo "test-slurm: needs root (slurmd starts the jobs)"; exit 1; }
	@for t in $(SLURM_TOOLS); do command -v $$t >/dev/null || missing=1; done; \
	if [ -n "$$missing" ]; then \
		command -v apt-get >/dev/null || { echo "test-slurm: SLURM is missing and there is no apt-get: install slurmctld, slurmd, slurm-client and munge"; exit 1; }; \
		apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurmctld slurmd slurm-client munge; \
	fi
	SPHSWEEP_REQUIRE_SLURM=1 $(PY) -m pytest -m slurm tests/pipeline/test_slurm.py

## validate: the slow validation suite
validate: $(STAMP)
	$(PY) -m pytest -m validation $(XDIST)

## test-slow: the tests kept out of the default run for their time (pytest -m slow; CI runs them after make test)
test-slow: $(STAMP)
	$(PY) -m pytest -m slow $(XDIST)

## accuracy: resolution ladders of the validation scenes, both models (docs/accuracy.md)
accuracy: $(STAMP)
	$(PY) -m sphsweep.bench.accuracy --out outputs/accuracy

## fig1: the report's Fig. 1 sweep (3 scenes x 2 viscosities) on the embedded defaults, one case
## per core at a time (Hydra's joblib launcher; the same results as one after another)
fig1: $(STAMP)
	$(PY) -m sphsweep +experiment=fig1 hydra/launcher=joblib hydra.sweep.dir=$(OUT)

## stress: stability maps (docs/stability.md), both models (3 scenes x time step x stiffness x viscosity x resolution), 2 cases at a time
stress: $(STAMP)
	$(PY) -m sphsweep +experiment=stability hydra.sweep.dir=outputs/stress/wcsph \
		hydra/launcher=joblib hydra.launcher.n_jobs=2
	$(PY) -m sphsweep +experiment=stability model=paper model.c0_factor=10 \
		model.gas_k=0.00125,0.005,0.02 viscosity=0,1,10 model.safety=1,2,4 scenario.duration=0.25 \
		hydra.sweep.dir=outputs/stress/paper hydra/launcher=joblib hydra.launcher.n_jobs=2

## bench: run time against error (docs/work-precision.md): sweep, scaling run, naive yardstick
bench: $(STAMP)
	$(PY) -m sphsweep.bench.work_precision --out outputs/bench

## bench-speed: the speed benchmark (docs/speed.md; prints and stores JSON lines)
bench-speed: $(STAMP)
	$(PY) -m sphsweep.bench.speed --out outputs/bench/speed.jsonl

## bench-neighbours: the stencil walk against a per-step neighbour list (prints and stores JSON lines)
bench-neighbours: $(STAMP)
	$(PY) -m sphsweep.bench.neighbour_list --out outputs/bench/neighbours.jsonl

clean:
	rm -rf $(VENV) outputs/fig1 outputs/bench outputs/accuracy outputs/stress
