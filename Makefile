# The two set-up commands of the README: `make reproduce` and `make test`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: reproduce test test-fast bench plan clean

# The replay test drives Debian's Chromium (Playwright never downloads a browser here).
CHROMIUM := /usr/bin/chromium

$(STAMP): setup.cfg pyproject.toml
	test -x $(CHROMIUM) || (apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y chromium)
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(STAMP)

# Plant profile(s) of the campaign (sim.profiles; comma-separated or all): ideal by the fidelity score,
# see docs/actuation.md.
PROFILE ?= ideal

reproduce: $(STAMP)
	$(BIN)/talos-wbc reproduce --profile $(PROFILE)

# The suite on TEST_WORKERS processes (pytest-xdist), each test file on one of them, so that a file's
# module fixtures (plans, installs, campaigns) are built once.
TEST_WORKERS ?= 2

test: $(STAMP)
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadfile

# The edit-test loop: every test but the closed-loop simulations and campaigns (marked slow).
test-fast: $(STAMP)
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadfile -m "not slow"

bench: $(STAMP)
	$(BIN)/python -m bench

plan: $(STAMP)
	$(BIN)/talos-wbc plan --all

clean:
	rm -rf results runs
