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

.PHONY: setup demo test lint mutants margins
setup: $(STAMP)

demo: $(STAMP)
	$(BIN)/armswing compare --out out/compare

lint: $(STAMP)
	$(BIN)/ruff check src tests $(wildcard benchmarks/*.py)
	$(BIN)/ruff format --check src tests $(wildcard benchmarks/*.py)
	$(BIN)/mypy

test: lint
	$(BIN)/python -m pytest -n 2 --dist loadgroup -q

# The margin check (benchmarks/margins.py): every built-in robot's nominal AS and NAS jump
# and Purple's 3-jump series under 5 noise seeds and 3 OpenBLAS core types; about 30 min.
margins: $(STAMP)
	$(BIN)/python benchmarks/margins.py --json

# Mutation testing (docs/mutation-testing.md): slow, so not part of `make test`.
mutants: $(STAMP)
	$(BIN)/python -m pip install --quiet -c constraints.txt -e ".[dev,mutation]"
	rm -rf mutants
	$(BIN)/mutmut run > mutants-run.log 2>&1 || true
	$(BIN)/mutmut results > mutants-survivors.txt 2>&1 || true
	$(BIN)/mutmut export-cicd-stats
	$(BIN)/python -c "import json; s = json.load(open('mutants/mutmut-cicd-stats.json')); \
	k = s['killed'] + s['timeout']; print(f\"mutation score: {k} of {s['total']} killed ({100 * k / s['total']:.1f} %), {s['survived']} survived, {s['no_tests']} without tests\")"
