# One virtual environment in .venv; every target installs what it needs first.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
# MUJOCO_GL: left to the package (egl on a Linux machine without a display, MuJoCo's default elsewhere)

.PHONY: install run test lint clean

$(BIN)/quadrupedgpt: pyproject.toml
	@$(PY) -c 'import sys; sys.exit(0 if sys.version_info >= (3, 11) else "error: Python >= 3.11 is needed (mujoco >= 4.0.1 has no wheels for " + sys.version.split()[0] + "); install python3.11 and run: make PY=python3.11")'
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e .
	touch $@

# Test dependencies: pytest, Ray (executor tests, a local two-node cluster), rerun-sdk (the recording is
# opened and checked), the optional backends whose code the tests drive on tiny local models, and the Go2's
# DDS binding (the sim bridge's loopback tests).
# torch is pinned to the CPU build that this project's machines hold.
$(VENV)/.test-deps: $(BIN)/quadrupedgpt
	$(BIN)/pip install -q "torch==2.13.0" -e ".[dev,ray,embeddings,clipseg,rerun,go2]"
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
