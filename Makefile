# dipc: two commands for a new user
#   make reproduce   # the paper's figures, Table 2 and the claims check, in results/
#   make test        # the test suite
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: install reproduce reproduce-quick lint test test-fast bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test,all]"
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

clean:
	rm -rf $(VENV) results results-quick .pytest_cache
