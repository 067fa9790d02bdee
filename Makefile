# armswing: the two commands of the README.
#   make demo   sets up .venv (if missing) and runs the main job
#   make test   sets up .venv (if missing) and runs lint, types and the test suite
# Set-up also installs the few Debian packages armswing needs (headless OpenGL, Chromium)
# through .ci/install-system-deps.sh, which does nothing when they are present, and
# compiles the controller's kernels once (python -m armswing.wbc.warmup).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

$(STAMP): pyproject.toml constraints.txt .ci/install-system-deps.sh
	bash .ci/install-system-deps.sh
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -c constraints.txt -e ".[dev]"
	$(BIN)/python -m armswing.wbc.warmup
	touch $(STAMP)

.PHONY: setup demo test lint
setup: $(STAMP)

demo: $(STAMP)
	$(BIN)/armswing compare --out out/compare

lint: $(STAMP)
	$(BIN)/ruff check src tests $(wildcard benchmarks/*.py)
	$(BIN)/ruff format --check src tests $(wildcard benchmarks/*.py)
	$(BIN)/mypy

test: lint
	$(BIN)/python -m pytest -n 2 --dist loadgroup -q
