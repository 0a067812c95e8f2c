# Quickstart: `make run` (the main job) and `make test` (the tests).
# Each creates .venv from nothing but python3 when it is missing.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
# Extras the tests install; CI adds sb3 (Stable-Baselines3 and torch, about 5 GB):
# make test TEST_EXTRAS=test,sb3. Without it the SB3 tests are skipped.
TEST_EXTRAS ?= test

.PHONY: run test lint bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# Stamp files re-install when pyproject.toml changes.
$(VENV)/.installed: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(VENV)/.installed-$(TEST_EXTRAS): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[$(TEST_EXTRAS)]"
	touch $@ $(VENV)/.installed

# The main job: train the default preset into runs/default, evaluate it on the
# dynamic model against the scripted tripod, a video where MuJoCo can render
# offscreen (the leading '-': a missing GL library prints what to install and
# does not fail the job), then the figures and the report, which plays the video.
run: $(VENV)/.installed
	$(BIN)/hexagait train --preset default --out runs/default --force
	$(BIN)/hexagait evaluate runs/default
	-$(BIN)/hexagait render runs/default
	$(BIN)/hexagait export runs/default
	$(BIN)/hexagait report runs/default

# The suite runs on every core (pytest-xdist); a file's tests stay on one
# worker, so its module-scoped fixtures are built once. Plain `pytest` runs
# them one after another, for debugging.
test: $(VENV)/.installed-$(TEST_EXTRAS)
	$(BIN)/python -m ruff check src tests bench
	$(BIN)/python -m pytest -n auto --dist loadfile

bench: $(VENV)/.installed-$(TEST_EXTRAS)
	$(BIN)/python bench/physics.py

clean:
	rm -rf $(VENV) runs
