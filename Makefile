# Two commands do all set-up: `make demo` (the main job) and `make test` (the tests).
# Each bootstraps a project-local virtual environment on first use and reuses it after.
PYTHON ?= python3
VENV ?= .venv
STAMP := $(VENV)/.installed-$(shell cat pyproject.toml | cksum | cut -d' ' -f1)
BIN := $(VENV)/bin
PYTEST_ARGS ?=

.PHONY: demo test lint bench clean-venv

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	@rm -f $(VENV)/.installed-*
	@touch $@

demo: $(STAMP)
	$(BIN)/rmini model check

test: $(STAMP)
	$(BIN)/ruff check rmini_drake tests
	$(BIN)/python -m pytest $(PYTEST_ARGS)

lint: $(STAMP)
	$(BIN)/ruff check rmini_drake tests

bench: $(STAMP)
	$(BIN)/rmini bench-ik

clean-venv:
	rm -rf $(VENV)
