# synchrofem — every target sets itself up from nothing (python3 with venv is all it needs).
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
SF     := $(VENV)/bin/synchrofem
STAMP  := $(VENV)/.installed-stamp

# Studies that `make study` runs (each is studies/<name>.toml; results in results/<its name>/).
STUDIES := analytic shift doe_analytic modal transient submodel mbd beyond

.PHONY: setup test study study-analytic study-shift study-modal study-doe-analytic \
        study-beyond study-mbd study-timed bench figures report meshes assumptions clean

setup: $(STAMP)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[dev,fast]'
	@touch $@

test: setup
	$(PY) -m ruff check .
	$(PY) -m pytest -q

study: setup
	@for s in $(STUDIES); do echo "== study $$s"; $(SF) study studies/$$s.toml || exit $$?; done
	$(SF) figure-map --doc docs/figures.md

# `make study` timed; writes results/pipeline_time.json (shown in the report)
study-timed:
	@start=$$(date +%s.%N); $(MAKE) study; rc=$$?; end=$$(date +%s.%N); \
	$(SF) pipeline-time --start $$start --end $$end --exit-code $$rc --command "make study"; \
	exit $$rc

study-analytic: setup
	$(SF) study studies/analytic.toml

study-shift: setup
	$(SF) study studies/shift.toml

study-modal: setup
	$(SF) study studies/modal.toml
	$(SF) study studies/transient.toml

study-doe-analytic: setup
	$(SF) study studies/doe_analytic.toml

bench: setup
	$(PY) -m synchrofem.bench

figures: setup
	@if [ -d results ]; then $(SF) figures; fi
	$(SF) figure-map --doc docs/figures.md

report: setup
	$(SF) report

study-beyond: setup
	$(SF) study studies/beyond.toml

study-mbd: setup
	$(SF) study studies/submodel.toml
	$(SF) study studies/mbd.toml

meshes: setup
	$(SF) mesh-defaults

assumptions: setup
	$(SF) assumptions --markdown > docs/assumptions.md

clean:
	rm -rf results .pytest_cache
