# Two commands do everything on a fresh machine: `make demo` and `make test`.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test bench bench-full lint clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/mtshapelets demo --out demo-output

# Three passes, fastest first: ruff (C901 / PLR0913 limits in pyproject.toml),
# the suite with every docstring example in src/, then the kernel-versus-twin
# tests again as plain Python (NUMBA_DISABLE_JIT=1: numba checks no bounds,
# Python does). The suite runs on two pytest-xdist workers, a test file per
# worker (--dist loadfile keeps each file's module fixtures in one process).
LINT_PATHS := src tests benchmarks scripts

test: $(STAMP)
	$(VENV)/bin/ruff check $(LINT_PATHS)
	$(PY) -m pytest -q -n 2 --dist loadfile --doctest-modules src tests
	NUMBA_DISABLE_JIT=1 $(PY) -m pytest -q -n 2 -p no:cacheprovider -m twin tests

bench: $(STAMP)
	$(PY) -m benchmarks.run

bench-full: $(STAMP)
	$(PY) -m benchmarks.run --full

lint: $(STAMP)
	$(VENV)/bin/ruff check $(LINT_PATHS)

clean:
	rm -rf $(VENV) demo-output .pytest_cache
