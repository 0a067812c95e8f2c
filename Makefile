# Quickstart: `make run` (the main job) and `make test` (the tests).
# Each creates .venv from nothing but python3 when it is missing.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: run test lint bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# Stamp files re-install when pyproject.toml changes.
$(VENV)/.installed: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(VENV)/.installed-test: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $@ $(VENV)/.installed

# Until training lands, the main job writes the model, shows the tripod's first
# state and checks in MuJoCo that every stable state's pose stands.
run: $(VENV)/.installed
	@echo "make run: training is not built yet; writing the model and checking that it stands"
	$(BIN)/hexagait model --out runs/model
	$(BIN)/hexagait states FBFBFB
	$(BIN)/hexagait stand

test: $(VENV)/.installed-test
	$(BIN)/python -m ruff check src tests bench
	$(BIN)/python -m pytest

bench: $(VENV)/.installed-test
	$(BIN)/python bench/physics.py

clean:
	rm -rf $(VENV) runs
