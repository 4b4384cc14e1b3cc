# The two commands: `make demo` and `make test`. Both create .venv and install the project when missing.
# `make test` = lint (ruff, mypy) + the docs site (strict) + the whole suite; `make test-fast` leaves out the @slow tests.
# `make docs` builds the documentation site into build/site/ (open build/site/index.html).
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp

.PHONY: setup demo test test-fast lint docs bench clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

setup: $(STAMP)

demo: setup
	$(BIN)/planlearn demo

lint: setup
	$(BIN)/ruff check src tests
	$(BIN)/ruff format --check src tests
	$(BIN)/mypy

docs: setup  # any warning fails: a broken link, a page left out of the nav, a docstring griffe cannot read
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --quiet --site-dir build/site

test: setup lint docs
	$(BIN)/python -m pytest -q -n 2

test-fast: setup lint  # the suite without the few physics-heavy @slow tests
	$(BIN)/python -m pytest -q -n 2 -m "not slow"

bench: setup
	$(BIN)/python -m planlearn.bench --out docs/notes/benchmarks.md

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache .mypy_cache
