# Two commands do all set-up: `make demo` (the main job) and `make test` (the tests).
# Each bootstraps a project-local virtual environment on first use and reuses it after.
PYTHON ?= python3
VENV ?= .venv
STAMP := $(VENV)/.installed-$(shell cat pyproject.toml | cksum | cut -d' ' -f1)
BIN := $(VENV)/bin
PYTEST_ARGS ?=
# The mplib benchmark peer pins numpy < 2: it gets its own environment.
PEER_PYTHON ?= python3
PEER_VENV := .venv-mplib
PEER_STAMP := $(PEER_VENV)/.installed-mplib-0.2.1

.PHONY: demo test lint bench peer-env clean-venv

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	@rm -f $(VENV)/.installed-*
	@touch $@

$(PEER_STAMP):
	@test -x $(PEER_VENV)/bin/python || $(PEER_PYTHON) -m venv $(PEER_VENV)
	$(PEER_VENV)/bin/python -m pip install --quiet "mplib==0.2.1" "numpy<2"
	@touch $@

peer-env: $(PEER_STAMP)

demo: $(STAMP)
	@echo "== paper mode: the paper's arm, snapshot at each leg start (stops at first contact)"
	$(BIN)/rmini run scenarios/seed_dynamic_50.yaml --output results/demo_paper
	@echo "== predictive mode: sensor -> estimator -> space-time legs, re-checked at 50 Hz (2 minutes)"
	$(BIN)/rmini run scenarios/seed_dynamic_50.yaml --mode predictive --duration 120 \
		--set perception.noise_std_m=0.005 --set perception.latency_s=0.03 --set planning.latency=measured \
		--output results/demo_predictive
	$(BIN)/rmini compare results/demo_paper results/demo_predictive

test: $(STAMP) $(PEER_STAMP)
	$(BIN)/ruff check rmini_drake tests tools
	$(BIN)/python -m pytest $(PYTEST_ARGS)

lint: $(STAMP)
	$(BIN)/ruff check rmini_drake tests tools

bench: $(STAMP) $(PEER_STAMP)
	$(BIN)/rmini bench-ik --output results/bench_ik
	$(BIN)/rmini bench scenarios/seed_benchmark.yaml --peer mplib --output results/bench

clean-venv:
	rm -rf $(VENV) $(PEER_VENV)
