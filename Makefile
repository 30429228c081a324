# sphsweep: every target makes its own environment from a bare machine (Python ≥ 3.11 on PATH).
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
OUT ?= outputs/fig1

.PHONY: venv test validate fig1 bench-speed clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test]"
	touch $(STAMP)

venv: $(STAMP)

## test: create the environment, install, run the default test suite (under 10 min on 2 cores)
test: $(STAMP)
	$(PY) -m pytest

## validate: the slow validation suite
validate: $(STAMP)
	$(PY) -m pytest -m validation

## fig1: the report's Fig. 1 sweep (3 scenes x 2 viscosities) on the embedded defaults
fig1: $(STAMP)
	$(PY) -m sphsweep +experiment=fig1 hydra.sweep.dir=$(OUT)

## bench-speed: the speed benchmark (prints and stores JSON lines)
bench-speed: $(STAMP)
	$(PY) -m sphsweep.bench.speed --out outputs/bench/speed.jsonl

clean:
	rm -rf $(VENV) outputs/fig1 outputs/bench
