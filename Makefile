# dipc: two commands for a new user
#   make reproduce   # the paper's figures, Table 2 and the claims check, in results/
#   make test        # the test suite
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: install reproduce reproduce-quick lint test bench clean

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
	MPLBACKEND=Agg $(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/dipc bench

clean:
	rm -rf $(VENV) results results-quick .pytest_cache
