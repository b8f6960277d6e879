# One-command set-up, test and benchmark. A second `make test` does not reinstall:
# the venv is rebuilt only when pyproject.toml changes.
PYTHON ?= python3
VENV ?= .venv
# The CPU build of torch; override for other machines, e.g. TORCH_SPEC="torch==2.5.1".
TORCH_SPEC ?= torch==2.13.0
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: venv lint docs docs-serve test test-long test-fast test-faults test-postgres test-ray mutate wheel-check bench bench-quick clean

venv: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --upgrade pip
	$(BIN)/python -m pip install "$(TORCH_SPEC)"
	$(BIN)/python -m pip install -e '.[dev]'
	touch $(STAMP)

# ruff: pycodestyle, pyflakes, isort, bugbear, pyupgrade (settings in pyproject.toml [tool.ruff]).
lint: $(STAMP)
	$(BIN)/ruff check .

# The documentation site into site/ (mkdocs.yml): strict, so a broken link, anchor, include or API reference fails;
# offline (the search index and the theme are local). The two variables quiet MkDocs' notices about its 2.0.
DOCS_ENV := NO_MKDOCS_2_WARNING=1 DISABLE_MKDOCS_2_WARNING=true
docs: $(STAMP)
	$(DOCS_ENV) $(BIN)/mkdocs build --strict --clean

docs-serve: $(STAMP)
	$(DOCS_ENV) $(BIN)/mkdocs serve

# Every test but the long end-to-end runs, in two pytest processes side by side on the 2 cores: the fault-injection
# tests (marker `faults`: commands in subprocesses, about 4 minutes) beside all the others (with coverage); the
# faults' log follows the others' and both must pass. Times: see docs/development.md#test-tiers (measured as CI
# runs it, with the PostgreSQL and Ray tests, .ci/tests starting the server and the cluster, and the wheel check
# beside it; without them those tests skip).
FAULTS_LOG := $(VENV)/faults.log
test: $(STAMP)
	@$(BIN)/python -m pytest -m "faults and not long" -p no:cacheprovider > $(FAULTS_LOG) 2>&1 & faults=$$!; \
	$(BIN)/python -m pytest -m "not long and not faults" --durations=25 --cov=aarb_env --cov=baselines \
		--cov=agents --cov-branch --cov-report=; others=$$?; \
	wait $$faults; status=$$?; echo "--- the fault-injection tests (exit status $$status) ---"; cat $(FAULTS_LOG); \
	[ $$others = 0 ] && [ $$status = 0 ]
	@$(BIN)/python tools/coverage_line.py

# The long end-to-end runs (marker `long` in pyproject.toml; about 13 minutes): the quick benchmark, sweep workers,
# trainings killed, interrupted or resumed, DAgger, rl-zoo3, the compiled nonlinear floor, the stress sweep,
# validation and tuning runs.
test-long: $(STAMP)
	$(BIN)/python -m pytest -m long

# The unit tier (under two minutes): everything not marked slow or integration (markers in pyproject.toml).
test-fast: $(STAMP)
	$(BIN)/python -m pytest -m "not slow and not integration"

# The fault-injection tests alone (each long command killed and run again; part of make test): about 4 minutes.
test-faults: $(STAMP)
	$(BIN)/python -m pytest -m faults

# The distributed sweep and benchmark tests against a throw-away PostgreSQL server (as CI runs them).
test-postgres: $(STAMP)
	bash -c 'source .ci/postgres.sh && trap postgres_stop EXIT && postgres_start && \
		AARB_REQUIRE_POSTGRES=1 $(BIN)/python -m pytest tests/test_distributed_postgres.py'

# The benchmark on a throw-away two-node Ray cluster on this machine (as CI runs it; one test kills a node).
test-ray: $(STAMP)
	bash -c 'source .ci/ray.sh && trap ray_stop EXIT && ray_start && \
		AARB_REQUIRE_RAY=1 $(BIN)/python -m pytest tests/test_ray.py'

# Mutation testing of the physics, the controllers and the evaluation protocol's verdict (mutmut; scope in
# pyproject.toml [tool.mutmut], test isolation in tests/mutation.py): 8980 mutants, well over 5 hours on 2 cores
# (H-infinity's 732 took 23 minutes, the protocol's 1953 30); the score, with the equivalent mutants of
# tools/equivalent_mutants.txt left out, and the survivors with their reasons in mutants/survivors.txt. Not part of
# `make test`.
mutate: $(STAMP)
	rm -rf mutants
	$(BIN)/mutmut run --max-children 2 > mutants.log 2>&1 || (tail -30 mutants.log; exit 1)
	$(BIN)/python tools/mutation_report.py

# Build the sdist and wheel, install the wheel into a fresh venv and run aarb from outside the repository.
wheel-check: $(STAMP)
	TORCH_SPEC="$(TORCH_SPEC)" PYTHON="$(PYTHON)" bash .ci/wheel_check.sh

# The benchmark: train the agents, evaluate everything, write runs/bench-<timestamp>/report.md (about 30 min on 2 cores).
bench: $(STAMP)
	$(BIN)/aarb bench

bench-quick: $(STAMP)
	$(BIN)/aarb bench --quick

clean:
	rm -rf $(VENV) build dist *.egg-info
