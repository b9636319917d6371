# dipc: two commands for a new user
#   make reproduce   # the paper's figures, Table 2 and the claims check, in results/
#   make test        # the test suite
#   make docs        # the documentation site, in docs/_build/html
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: install reproduce reproduce-quick lint test test-fast bench docs clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test,all,docs]"
	touch $(STAMP)

install: $(STAMP)

reproduce: $(STAMP)
	$(BIN)/dipc reproduce --out results

reproduce-quick: $(STAMP)
	$(BIN)/dipc reproduce --quick --out results-quick

lint: $(STAMP)
	$(BIN)/ruff check src tests scripts
	$(BIN)/ruff format --check src tests scripts

test: $(STAMP) lint
	MPLBACKEND=Agg $(BIN)/python -m pytest -q --durations=15

# the edit loop: lint, then the tests but the slow ones and the implementation checks (make test runs all)
test-fast: $(STAMP) lint
	MPLBACKEND=Agg $(BIN)/python -m pytest -q -m "not impl and not slow"

bench: $(STAMP)
	$(BIN)/dipc bench

# the site: prose pages (MyST), the API reference (autosummary) and the CLI reference (docs/_ext);
# warnings are errors, so a broken page or docstring fails the build
docs: $(STAMP)
	MPLBACKEND=Agg $(BIN)/sphinx-build -W --keep-going -b html docs docs/_build/html

clean:
	rm -rf $(VENV) results results-quick .pytest_cache docs/_build
