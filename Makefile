# The two commands of the README: `make demo` and `make test`. Each creates .venv when it
# is missing and installs gisdsl and every plugin distribution under plugins/ into it.
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
PLUGINS := $(wildcard plugins/*/pyproject.toml)
SOURCES := pyproject.toml $(PLUGINS) $(wildcard plugins/*/src/*/*.py)

.PHONY: install test test-all demo bench clean

$(BIN)/python:
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "make: $(PYTHON) not found; run 'make PYTHON=python3 ...'"; exit 2; }
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): $(BIN)/python $(SOURCES)
	$(BIN)/python -m pip install --quiet -e '.[dev]' $(foreach p,$(dir $(PLUGINS)),-e ./$(p))
	@touch $(STAMP)

install: $(STAMP)

test: $(STAMP)
	$(BIN)/python -m pytest -q

test-all: $(STAMP)
	$(BIN)/python -m pytest -q -m ''

# The main job on the published grippers site: a sampled validation campaign with every
# installed planner (a few minutes on 2 cores). Run it again and it resumes: stored runs
# are kept.
DEMO_SAMPLE ?= 20
demo: $(STAMP)
	$(BIN)/gisdsl check examples/custom_grippers.gis
	$(BIN)/gisdsl compile examples/custom_grippers.gis
	$(BIN)/gisdsl validate examples/custom_grippers.gis --planners all --sample $(DEMO_SAMPLE) --timeout 10 \
		--db build/demo/results.sqlite --report build/demo/report

bench: $(STAMP)
	$(BIN)/python bench/compile_scale.py

clean:
	rm -rf $(VENV) build .pytest_cache .hypothesis
