# diffobs — every target builds its own virtual environment from pyproject.toml.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
RUNS   ?= runs

.PHONY: test test-all reproduce-paper lint format bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(STAMP)

test: $(STAMP)  ## the fast suite (a few minutes)
	$(BIN)/pytest -q -m "not slow"

test-all: $(STAMP)  ## everything, the slow marker included (what .ci/run runs)
	$(BIN)/pytest -q

reproduce-paper: $(STAMP)  ## the paper's section IV into runs/paper/
	$(BIN)/diffobs run experiments/paper_open_loop.yaml --out-dir $(RUNS)/paper
	$(BIN)/diffobs run experiments/paper_closed_loop.yaml --out-dir $(RUNS)/paper
	$(BIN)/diffobs report $(RUNS)/paper/paper-open-loop.mcap
	$(BIN)/diffobs report $(RUNS)/paper/paper-closed-loop.mcap
	$(BIN)/diffobs info $(RUNS)/paper/paper-open-loop.mcap
	$(BIN)/diffobs info $(RUNS)/paper/paper-closed-loop.mcap

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

format: $(STAMP)
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

clean:
	rm -rf $(VENV) build *.egg-info $(RUNS)
