# Everything a fresh machine needs: `make run` (main job) and `make test`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
EXTRAS ?= dev,dask,parquet,report

.PHONY: run test lint install clean

$(BIN)/gaitopt: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e ".[$(EXTRAS)]"
	touch $@

install: $(BIN)/gaitopt

## The main job: a short optimisation of the walk on the simulated robot.
run: install
	$(BIN)/gaitopt optimize --trials 60

test: install
	$(BIN)/python -m pytest

lint: install
	$(BIN)/ruff check src tests bench
	$(BIN)/ruff format --check src tests bench

clean:
	rm -rf $(VENV) runs
