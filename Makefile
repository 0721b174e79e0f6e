# Quick start: `make demo` (the reproduction report) and `make test` (the suite).
# Both create .venv on first use: `demo` installs the package alone (its dependencies are all
# the reproduction and its figures need), `test` adds the test extra to the same .venv.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.dlsik-installed
CORE_STAMP := $(VENV)/.dlsik-core-installed
RESULTS ?= results
# the placo and EmbodiK servo peers pin Pinocchio 3.8: an environment of their own (make peers-venv)
PEERS_VENV := .venv-peers-cpp
PEERS_CPP ?= "placo>=0.10,<1" "embodik>=0.23,<1"

.PHONY: test test-all demo bench bench-check bench-docs bench-results bench-peers peers-venv docs install clean browser \
	fuzz compat compat-oldest

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP) $(CORE_STAMP)

# the package and its dependencies only (no extra): what `make demo` needs
$(CORE_STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e .
	touch $(CORE_STAMP)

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

# the warmup compiles in one worker process per core; `make test` skips the tests marked slow
# (pytest -m "not slow") unless CI is set: CI, and `make test-all`, run every test
PYTEST_MARKS := $(if $(CI),,-m "not slow")
# the suite runs in one pytest-xdist worker process per core, a test file to a worker (module
# fixtures such as the quick reproduction run once); PYTEST_WORKERS=0 runs it in this process
PYTEST_WORKERS ?= auto
PYTEST_PAR := $(if $(filter 0,$(PYTEST_WORKERS)),,-n $(PYTEST_WORKERS) --dist loadfile)
# --durations: the slowest tests of every run are printed (what to cut next for the suite's time)
test: $(STAMP) browser
	$(BIN)/dlsik warmup --quiet
	$(BIN)/python -m pytest $(PYTEST_PAR) $(PYTEST_MARKS) --durations=15

test-all: $(STAMP) browser
	$(BIN)/dlsik warmup --quiet
	$(BIN)/python -m pytest $(PYTEST_PAR)

demo: $(CORE_STAMP)
	$(BIN)/dlsik warmup
	$(BIN)/dlsik reproduce --out $(RESULTS)
	@echo "report: $(RESULTS)/report.md"

# the peers of the benchmarks (roboticstoolbox, TRAC-IK, pink, mink, daqp) into .venv
bench-peers: $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[peers]"

bench: bench-peers
	$(BIN)/dlsik bench

# every benchmark in its quick mode against benchmarks/floors.toml (exit 1 when a check is worse
# than its floor by more than its band); peers that are not installed are skipped and said so
bench-check: $(STAMP)
	$(BIN)/dlsik warmup --quiet
	$(BIN)/python benchmarks/check.py

# the full benchmarks, each writing benchmarks/results/NAME.json; then `make bench-docs`
BENCHMARKS ?= kinematics inverse clik servo tree_servo trees collision ik kernel_args urdf_load reach coldstart views
bench-results: bench-peers
	$(BIN)/dlsik warmup --quiet
	for b in $(BENCHMARKS); do $(BIN)/python benchmarks/$$b.py || exit 1; done

# the tables of README.md and docs/benchmarks.md from benchmarks/results/*.json
bench-docs: $(CORE_STAMP)
	$(BIN)/python -m dlsik.bench.render README.md docs/benchmarks.md

$(PEERS_VENV)/bin/python:
	$(PYTHON) -m venv $(PEERS_VENV)
	$(PEERS_VENV)/bin/python -m pip install --quiet --upgrade pip

peers-venv: | $(PEERS_VENV)/bin/python
	$(PEERS_VENV)/bin/python -m pip install --quiet $(PEERS_CPP)
	@$(PEERS_VENV)/bin/python -c "import importlib.metadata as m; print('$(PEERS_VENV):', ', '.join(d + ' ' + m.version(d) for d in ('placo', 'embodik', 'pin')))"

docs: $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[docs]"
	$(BIN)/mkdocs build --strict
	@echo "documentation: site/index.html"

clean:
	rm -rf $(VENV) $(PEERS_VENV) $(RESULTS) .pytest_cache site

# the long fuzz runs (fresh seeds, thousands of cases per target); CI runs the short fixed-seed ones
fuzz: $(STAMP)
	DLSIK_FUZZ=long $(BIN)/python -m pytest tests/fuzz -q

# The suite on every supported Python found (docs/compat.md): each in its own .venv<XY> with the
# newest numba/numpy that pip resolves, one after another (they share the cores). Give other
# interpreters by path: make compat COMPAT_PYTHONS="/opt/py313/bin/python3.13 python3.11"
COMPAT_PYTHONS ?= python3.11 python3.12 python3.13
compat:
	@found=0; for py in $(COMPAT_PYTHONS); do \
	  v=$$($$py -c 'import sys; print("%d%d" % sys.version_info[:2])' 2>/dev/null) \
	    || { echo "compat: $$py not found (or does not run), skipped"; continue; }; \
	  echo "compat: $$($$py --version) ($$py) in .venv$$v"; \
	  $(MAKE) --no-print-directory test PYTHON=$$py VENV=.venv$$v || exit 1; \
	  found=$$((found + 1)); \
	done; \
	if [ $$found -eq 0 ]; then echo "compat: none of $(COMPAT_PYTHONS) found"; exit 1; fi; \
	echo "compat: the suite passed on $$found Python(s)"

# The suite with the oldest numpy, numba and cffi that the pins allow (pyproject.toml), on $(PYTHON),
# in .venv-oldest (pip picks the other packages to fit them)
OLDEST ?= numpy==2.0.2 numba==0.60.0 cffi==1.17.1
OLDEST_VENV ?= .venv-oldest
compat-oldest:
	$(MAKE) --no-print-directory $(OLDEST_VENV)/bin/python VENV=$(OLDEST_VENV)
	$(OLDEST_VENV)/bin/python -m pip install --quiet -e ".[test]" $(OLDEST)
	touch $(OLDEST_VENV)/.dlsik-installed
	$(MAKE) --no-print-directory test VENV=$(OLDEST_VENV)
