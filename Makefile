# Quickstart: `make run` (the main job) and `make test` (the tests).
# Each creates .venv from nothing but python3 when it is missing.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
# Extras the tests install; CI adds sb3 (Stable-Baselines3 and torch, about 5 GB):
# make test TEST_EXTRAS=test,sb3. Without it the SB3 tests are skipped.
TEST_EXTRAS ?= test

# The lock: the exact releases the tests and docs/results.md were measured with. Every
# install here is constrained by it; pyproject.toml keeps ranges for library users.
LOCK := requirements/lock.txt
# `make test-latest` tries the newest releases the ranges allow, in a venv of its own.
LATEST := .venv-latest

.PHONY: run test test-latest lock lint bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# Stamp files re-install when pyproject.toml or the lock changes.
$(VENV)/.installed: pyproject.toml $(LOCK) | $(BIN)/python
	$(BIN)/python -m pip install --quiet -c $(LOCK) -e .
	touch $@

$(VENV)/.installed-$(TEST_EXTRAS): pyproject.toml $(LOCK) | $(BIN)/python
	$(BIN)/python -m pip install --quiet -c $(LOCK) -e ".[$(TEST_EXTRAS)]"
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

# The suite on the newest releases that pyproject.toml's ranges allow, without the lock:
# a new MuJoCo, numpy or Gymnasium is found here, not by a user.
test-latest:
	test -x $(LATEST)/bin/python || $(PYTHON) -m venv $(LATEST)
	$(LATEST)/bin/python -m pip install --quiet --upgrade pip
	$(LATEST)/bin/python -m pip install --quiet --upgrade --upgrade-strategy eager \
		-e ".[$(TEST_EXTRAS)]"
	$(LATEST)/bin/python -m pip list --format=freeze | grep -iE '^(mujoco|numpy|scipy|gymnasium)=='
	$(LATEST)/bin/python -m ruff check src tests bench
	$(LATEST)/bin/python -m pytest -n auto --dist loadfile

# Refresh the lock: the newest releases the ranges allow, under requirements/pins.txt's
# deliberate pins, for every extra. Then run `make test` (and the figures you quote).
lock: | $(BIN)/python
	$(BIN)/python -m pip install --quiet "pip-tools>=7.4"
	$(BIN)/pip-compile --quiet --upgrade --all-extras --strip-extras --no-emit-index-url \
		--no-emit-find-links --constraint requirements/pins.txt --output-file $(LOCK) \
		pyproject.toml
	@# A local build label (torch's "+cpu", from this machine's disk) is not on PyPI;
	@# "==X.Y.Z" still takes that build where it lies on disk.
	sed -i -E 's/^([A-Za-z0-9_.-]+==[^+ ]+)\+[A-Za-z0-9.]+/\1/' $(LOCK)

bench: $(VENV)/.installed-$(TEST_EXTRAS)
	$(BIN)/python bench/physics.py

clean:
	rm -rf $(VENV) $(LATEST) runs
