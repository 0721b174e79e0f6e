# Quick start: `make demo` (the reproduction report) and `make test` (the suite).
# Both create .venv on first use and install the package into it.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.dlsik-installed
RESULTS ?= results

.PHONY: test demo bench install clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

install: $(STAMP)

test: $(STAMP)
	$(BIN)/dlsik warmup --quiet
	$(BIN)/python -m pytest

demo: $(STAMP)
	$(BIN)/dlsik warmup
	$(BIN)/dlsik reproduce --out $(RESULTS)
	@echo "report: $(RESULTS)/report.md"

bench: $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[peers]"
	$(BIN)/dlsik bench

clean:
	rm -rf $(VENV) $(RESULTS) .pytest_cache
