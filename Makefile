# Everything a fresh machine needs: `make run` (main job) and `make test`.
# Each target creates .venv/ on first use and installs what it needs into it.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
# `make run` needs the core and the simulated robot (sim: MuJoCo); the tests also
# exercise the optional extras (Dask, Parquet export, the peer optimisers, the report's
# figures and video, the field server and its page in a browser, the docs' images).
RUN_EXTRAS ?= sim
TEST_EXTRAS ?= dev,sim,dask,parquet,peers,plot,report,field,browser,docs

.PHONY: run test lint install clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip

$(VENV)/.installed-run: pyproject.toml constraints.txt | $(BIN)/python
	$(BIN)/pip install -q -c constraints.txt -e ".$(if $(RUN_EXTRAS),[$(RUN_EXTRAS)])"
	touch $@

$(VENV)/.installed-test: pyproject.toml constraints.txt | $(BIN)/python
	$(BIN)/pip install -q -c constraints.txt -e ".[$(TEST_EXTRAS)]"
	touch $@ $(VENV)/.installed-run

install: $(VENV)/.installed-run

## The main job: a short optimisation of the walk on the simulated robot.
run: $(VENV)/.installed-run
	$(BIN)/gaitopt optimize --trials 60

# The test files spread over every core, a file to one process (its module fixtures
# built once); plain `pytest` runs them in one process.
test: $(VENV)/.installed-test
	$(BIN)/python -m pytest -n auto --dist loadfile

lint: $(VENV)/.installed-test
	$(BIN)/ruff check src tests bench
	$(BIN)/ruff format --check src tests bench

clean:
	rm -rf $(VENV) runs
