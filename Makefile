# StrideLab: `make run` starts the lab on SQLite, `make test` runs the whole suite.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
FRONTEND_STAMP := frontend/node_modules/.installed
STATIC_STAMP := backend/static/index.html
API_TYPES := frontend/src/api/schema.d.ts
CHROMIUM ?= /usr/bin/chromium
# This machine sets PYTHONDONTWRITEBYTECODE=1: every Python process would compile each module it
# imports anew (a server's start took 8.8 s of CPU, 4.0 s from cached bytecode; `make test` starts
# many of them). Our Pythons cache their bytecode (in .venv and in __pycache__/, ignored by git).
unexport PYTHONDONTWRITEBYTECODE
# pytest processes: the suite mostly waits on the servers, workers and browsers it starts
PYTEST_WORKERS ?= 3

.PHONY: run test install lint typecheck pytest vitest frontend chromium postgres lock bench fuzz mutants screenshots clean

install: $(STAMP)

# uv installs the lock (a fresh venv in about 15 s, where pip took 76 s), from the indexes that
# pip is configured with here (scripts/uv_index_args.py: uv reads no pip configuration).
UV_VERSION := 0.13.15
UV := $(BIN)/uv
$(STAMP): requirements.lock pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q uv==$(UV_VERSION)
	$(UV) pip install --python $(BIN)/python -q $$($(BIN)/python scripts/uv_index_args.py) -r requirements.lock
	$(UV) pip install --python $(BIN)/python -q --no-deps -e .
	touch $@

$(FRONTEND_STAMP): frontend/package.json frontend/package-lock.json
	cd frontend && npm ci --no-audit --no-fund
	touch $@

frontend: $(STATIC_STAMP)

# The dashboard's API types are generated from the server's OpenAPI schema on every build.
$(API_TYPES): $(STAMP) $(FRONTEND_STAMP) $(shell find backend -name '*.py' 2>/dev/null)
	$(BIN)/stridelab openapi > frontend/openapi.json
	cd frontend && npm run -s generate-api

$(STATIC_STAMP): $(API_TYPES) $(shell find frontend/src -type f -not -name schema.d.ts 2>/dev/null) frontend/index.html
	cd frontend && npm run -s build

# Two `make test` on a fresh machine both get here: one installs at a time (flock), and the other
# finds it installed once it has the lock; apt waits for an apt run that is not ours.
APT := apt-get -qq -o DPkg::Lock::Timeout=600
chromium:
	@test -x $(CHROMIUM) || flock /tmp/stridelab-apt.lock sh -c 'test -x $(CHROMIUM) || { \
	  $(APT) update && DEBIAN_FRONTEND=noninteractive $(APT) install -y --no-install-recommends \
	  chromium fonts-liberation >/dev/null; }'

postgres:
	@pg_isready -q -h 127.0.0.1 -p 5432 || { pg_ctlcluster --skip-systemctl-redirect $$(ls /etc/postgresql) main start && sleep 2; }
	@pg_isready -h 127.0.0.1 -p 5432

run: install frontend
	$(BIN)/stridelab lab

lint: install
	$(BIN)/ruff check backend sim_worker tests bench migrations scripts
	$(BIN)/ruff format --check backend sim_worker tests bench migrations scripts
	$(BIN)/lint-imports

typecheck: install
	$(BIN)/mypy

vitest: $(API_TYPES)
	cd frontend && npm run -s typecheck && npx vitest run

# The second phase collects only the files that mark a test `alone` (the whole suite's collection,
# to select two tests, took 6.7 s of CPU; these two files 4.1 s).
ALONE_FILES = $(shell grep -rlE --include='*.py' 'mark\.alone' tests)
pytest: install frontend chromium postgres
	STRIDELAB_CHROMIUM=$(CHROMIUM) $(BIN)/pytest -n $(PYTEST_WORKERS) --dist loadgroup -m "not alone" --durations=15
	STRIDELAB_CHROMIUM=$(CHROMIUM) $(BIN)/pytest -m alone --durations=5 $(ALONE_FILES)

# The checks and pytest's prerequisites side by side (each target's output kept together), then
# pytest: on a fresh clone, mypy, tsc and vitest, the dashboard build and Chromium's install overlap.
test:
	$(MAKE) -j3 --output-sync=target lint typecheck vitest frontend chromium postgres
	$(MAKE) pytest

lock: install
	$(UV) pip compile pyproject.toml --extra dev --python-version 3.11 -q -o requirements.lock
	$(UV) pip compile pyproject.toml --python-version 3.11 -q -c requirements.lock -o requirements-runtime.lock

# The schemathesis run of tests/server/test_fuzz.py, deeper than in `make test` (nightly).
FUZZ_EXAMPLES ?= 300
fuzz: install postgres
	STRIDELAB_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) $(BIN)/pytest tests/server/test_fuzz.py -q --timeout 3600

# Mutation testing of backend/engine/ against tests/engine/ ([tool.mutmut] in pyproject.toml). Fails
# when a mutant survives that docs/engine.md does not list as equivalent.
MUTANT_WORKERS ?= 2
mutants: install
	rm -rf mutants
	$(BIN)/mutmut run --max-children $(MUTANT_WORKERS) >/dev/null || true
	$(BIN)/mutmut results | sed 's/^ *//' | sort > mutants/results.txt
	sed -n 's/^- `\(backend[^`]*\)`.*/\1: survived/p' docs/engine.md | sort > mutants/equivalent.txt
	diff mutants/equivalent.txt mutants/results.txt && echo "no surviving non-equivalent mutant"

bench: install
	$(BIN)/python bench/trial_speed.py --json

screenshots: install frontend chromium
	$(BIN)/python scripts/screenshots.py docs/screenshots

clean:
	rm -rf $(VENV) frontend/node_modules backend/static var
