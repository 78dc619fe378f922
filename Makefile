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
	$(BIN)/python -m compileall -q api core cli reports experiments  # .pyc even under PYTHONDONTWRITEBYTECODE
	touch $(STAMP)

# In parallel, a worker per core (at most 4), after one process per worker has compiled every
# observer into numba's cache (tests/warm_cache.py); the slowest tests are printed at the end.
PYTEST := $(BIN)/pytest -q -n auto --maxprocesses=4 --durations=15

test: $(STAMP)  ## the suite without the slow marker
	$(PYTEST) -m "not slow"

test-all: $(STAMP)  ## everything, the slow marker included (what .ci/run runs)
	$(PYTEST)

# The paper's section IV, its noise-free claims, the ablations, a noise sweep, the estimators
# at their shipped settings and the trade-off study of each over its own tuning: every run,
# every page (`diffobs report DIR`: each run's, each experiment's index), the comparison
# pages, then the table of claims and the index of it all; fails if a claim does not hold.
# Each step says which of how many it is.
PAPER := $(RUNS)/paper
STEPS := 12
reproduce-paper: $(STAMP)  ## the paper's section IV into runs/paper/, checked; ends with its index
	@rm -rf $(PAPER); mkdir -p $(PAPER); status=0; n=0; \
	step() { n=$$((n + 1)); echo; echo "[$$n/$(STEPS)] $$*"; }; \
	step "section IV-A, the open loop"; \
	$(BIN)/diffobs run experiments/paper_open_loop.yaml --out-dir $(PAPER) || status=1; \
	step "section IV-B, the closed loop"; \
	$(BIN)/diffobs run experiments/paper_closed_loop.yaml --out-dir $(PAPER) || status=1; \
	for spec in paper_noise_free ablations noise_sweep estimators estimators_mc; do \
	  step "$$(echo $$spec | tr _ ' ') (experiments/$$spec.yaml)"; \
	  $(BIN)/diffobs run experiments/$$spec.yaml --out-dir $(PAPER) -q || status=1; done; \
	step "the Monte Carlo of the other estimators (ekf, kinematic-ekf, finite-difference)"; \
	for kind in ekf kinematic-ekf; do \
	  $(BIN)/diffobs run experiments/estimators_mc.yaml --out-dir $(PAPER) -q \
	    --set name=estimators-mc-$$kind --set observer.kind=$$kind \
	    --set 'observer.initial_std={x: 0.01, y: 0.01, theta: 0.01, v: 0.5, omega: 0.5}' \
	    || status=1; done; \
	$(BIN)/diffobs run experiments/estimators_mc.yaml --out-dir $(PAPER) -q \
	  --set name=estimators-mc-finite-difference --set observer.kind=finite-difference \
	  --set observer.cutoff_hz=5 || status=1; \
	step "the trade-off studies (exact model, friction -50 %, +50 %)"; \
	for spec in tradeoff tradeoff_friction_minus_50 tradeoff_friction_plus_50; do \
	  $(BIN)/diffobs run experiments/$$spec.yaml --out-dir $(PAPER) -q || status=1; done; \
	step "every run's page and each experiment's index"; \
	$(BIN)/diffobs report $(PAPER) || status=1; \
	step "the comparison pages"; \
	$(BIN)/diffobs report $(PAPER)/ablations/*.mcap -o $(PAPER)/ablations.html || status=1; \
	$(BIN)/diffobs report $(PAPER)/paper-noise-free/*.mcap -o $(PAPER)/no-coulomb.html || status=1; \
	E=$(PAPER)/estimators; \
	$(BIN)/diffobs report $$E/base.mcap $$E/ekf.mcap $$E/kinematic-ekf.mcap \
	  $$E/finite-difference.mcap -o $(PAPER)/estimators.html || status=1; \
	$(BIN)/diffobs report $$E/ii-independent.mcap $$E/ekf-independent.mcap \
	  $$E/kinematic-ekf-independent.mcap $$E/finite-difference-independent.mcap \
	  $$E/wheel-odometry-independent.mcap $$E/kinematic-ekf-encoders-gyro.mcap \
	  -o $(PAPER)/estimators-independent.html || status=1; \
	$(BIN)/diffobs report $(PAPER)/estimators-mc*/*-mc.mcap -o $(PAPER)/estimators-mc.html || status=1; \
	$(BIN)/diffobs report $(PAPER)/tradeoff/tradeoff.json $(PAPER)/tradeoff-friction-*/tradeoff.json \
	  -o $(PAPER)/tradeoff.html || status=1; \
	step "the paper's claims, and the index of it all"; \
	$(BIN)/diffobs checks $(PAPER) || status=1; \
	$(BIN)/python docs/readme_claims.py $(PAPER) || status=1; \
	$(BIN)/diffobs report $(PAPER) || status=1; \
	echo; echo "Open $(PAPER)/index.html: every experiment, page and run of the paper."; \
	exit $$status

# The bench measures diffobs as a user installs it (pip install '.[dask]': the extra its cluster
# row needs): an environment of its own, without the test extras, the tree installed afresh.
BENCH_VENV := .venv-bench
$(BENCH_VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(BENCH_VENV)
	$(BENCH_VENV)/bin/pip install --quiet --upgrade pip
	$(BENCH_VENV)/bin/pip install --quiet '.[dask]'
	touch $@

bench: $(BENCH_VENV)/.installed  ## every speed target as a ratio measured in one process (docs/performance.md)
	$(BENCH_VENV)/bin/pip install --quiet --no-deps --force-reinstall .
	$(BENCH_VENV)/bin/python benchmarks/run.py

lint: $(STAMP)  ## ruff, then mypy on core/ and api/ (docs/design.md §Type checking)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy

format: $(STAMP)
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

clean:
	rm -rf $(VENV) $(BENCH_VENV) build *.egg-info $(RUNS)
