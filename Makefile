# Quick start: `make demo` (the reproduction report) and `make test` (the suite).
# Both create .venv on first use and install the package into it.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.dlsik-installed
RESULTS ?= results

.PHONY: test demo bench docs install clean browser fuzz

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

install: $(STAMP)

# Chromium for the viewer's browser tests (tests/viewer): Debian's package when it is missing;
# where it cannot be installed those tests skip and say why
CHROMIUM ?= /usr/bin/chromium
browser:
	@if [ -x $(CHROMIUM) ]; then :; \
	elif command -v apt-get >/dev/null 2>&1 && [ "$$(id -u)" = 0 ]; then \
	  echo "installing chromium (Debian) for the viewer's browser tests"; \
	  { DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium || { apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium; }; } \
	    > /tmp/dlsik-apt-chromium.log 2>&1 \
	  || echo "chromium could not be installed (see /tmp/dlsik-apt-chromium.log): the browser tests will skip"; \
	else echo "no $(CHROMIUM) and no apt-get as root: the viewer's browser tests will skip"; fi

test: $(STAMP) browser
	$(BIN)/dlsik warmup --quiet
	$(BIN)/python -m pytest

demo: $(STAMP)
	$(BIN)/dlsik warmup
	$(BIN)/dlsik reproduce --out $(RESULTS)
	@echo "report: $(RESULTS)/report.md"

bench: $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[peers]"
	$(BIN)/dlsik bench

docs: $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[docs]"
	$(BIN)/mkdocs build --strict
	@echo "documentation: site/index.html"

clean:
	rm -rf $(VENV) $(RESULTS) .pytest_cache site

# the long fuzz runs (fresh seeds, thousands of cases per target); CI runs the short fixed-seed ones
fuzz: $(STAMP)
	DLSIK_FUZZ=long $(BIN)/python -m pytest tests/fuzz -q
