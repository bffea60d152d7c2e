# One virtual environment in .venv; every target installs what it needs first.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
export MUJOCO_GL ?= egl

.PHONY: install run test lint clean

$(BIN)/quadrupedgpt: pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e .
	touch $@

# Test dependencies: pytest, Ray (executor tests), and the optional backends whose code the tests
# drive on tiny local models. torch is pinned to the CPU build that this project's machines hold.
$(VENV)/.test-deps: $(BIN)/quadrupedgpt
	$(BIN)/pip install -q "torch==2.13.0" -e ".[dev,ray,embeddings,clipseg]"
	touch $@

install: $(BIN)/quadrupedgpt

run: install
	$(BIN)/quadrupedgpt run

test: $(VENV)/.test-deps
	$(BIN)/python -m pytest -q

lint: install
	$(BIN)/ruff check src tests

clean:
	rm -rf $(VENV) out
