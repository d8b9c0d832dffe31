# Two entry points for a fresh clone: `make render` (the main job) and `make test` (the whole suite).
# Both create .venv and install the project (with its dev tools) on first use.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
export MUJOCO_GL ?= egl

.PHONY: setup render test lint bench clean

setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e ".[dev]"
	$(BIN)/pip install -q --no-deps mediapipe==0.10.14  # BlazePose weights only (its own dependencies clash)
	touch $@

render: setup
	$(BIN)/simgen render --scenario circle

# -n auto: one pytest-xdist worker per CPU core; --dist loadfile: each test file on one worker, so module and
# session fixtures (rendered datasets, the bad-input world) are built once, not once per worker; the files with
# slow tests start first (tests/conftest.py).
test: setup
	$(BIN)/python -m pytest -n auto --dist loadfile

lint: setup
	$(BIN)/ruff check .

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache
