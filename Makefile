# rotordrop — every target creates and uses the local virtual environment .venv by itself.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
# pytest-xdist workers for the suites: one per core (JOBS=0 runs the tests in one process)
JOBS   ?= auto
DECKS  := $(wildcard decks/*.toml)
SOURCES := $(shell find rotordrop_cli -name '*.py')
SCENARIOS := $(wildcard decks/scenarios/*.toml)
REPORTS := $(patsubst decks/%.toml,reports/.%.done,$(DECKS)) \
           $(patsubst decks/scenarios/%.toml,reports/.%.done,$(SCENARIOS))

.DEFAULT_GOAL := help
.PHONY: help install run test test-slow test-long test-all test-nojit schemas report calibrate bench lint clean

help:  ## list the targets
	@grep -E '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | awk -F ':.*## ' '{printf "  make %-10s %s\n", $$1, $$2}'

$(STAMP): pyproject.toml
	test -d $(VENV) || $(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[dev]'
	touch $(STAMP)

install: $(STAMP)  ## create .venv and install rotordrop with its test tools

run: $(STAMP)  ## run the demo deck (decks/nedo.toml): HDF5 + plots in out/nedo/
	$(BIN)/rotordrop run decks/nedo.toml --out out/nedo

test: $(STAMP)  ## run the test suite (slow physics checks excluded), one worker per core
	$(BIN)/pytest -q -n $(JOBS) --dist loadfile

test-slow: $(STAMP)  ## run only the slow physics checks (paper drops, convergence; a few minutes)
	$(BIN)/pytest -q -n $(JOBS) --dist loadfile -m slow

test-long: $(STAMP)  ## the whole spin-downs (30000 rpm to rest: ~15 min; 50000 rpm; not in CI)
	$(BIN)/pytest -q -n $(JOBS) --dist loadfile -m long

test-all: $(STAMP)  ## the fast suite, then the slow physics checks (what CI runs)
	$(BIN)/pytest -q -n $(JOBS) --dist loadfile
	$(BIN)/pytest -q -n $(JOBS) --dist loadfile -m slow

test-nojit: $(STAMP)  ## run the suite with numba JIT disabled (pure-Python kernels)
	NUMBA_DISABLE_JIT=1 $(BIN)/pytest -q

schemas: $(STAMP)  ## regenerate schemas/deck.schema.json from the pydantic models
	$(BIN)/rotordrop schema --out schemas

# A deck reruns when its file, or the deck it extends (extends = "base.toml"), changed.
reports/.%.done: decks/%.toml $(STAMP) $(SOURCES)
	$(BIN)/rotordrop run $< --out reports/$*
	touch $@

# failure scenarios (decks/scenarios/): the same, into reports/<name>/ beside the paper runs
reports/.%.done: decks/scenarios/%.toml $(STAMP) $(SOURCES)
	$(BIN)/rotordrop run $< --out reports/$*
	touch $@

deck_base = $(addprefix $(dir $(1)),$(shell sed -n 's/^extends *= *"\(.*\)".*/\1/p' $(1)))
$(foreach d,$(DECKS) $(SCENARIOS),$(eval reports/.$(basename $(notdir $(d))).done: $(call deck_base,$(d))))

report: $(REPORTS)  ## run every deck whose inputs (deck, base deck, code) changed; write reports/index.md
	$(BIN)/rotordrop index reports

CAL := reports/calibration
CAL_FLAGS ?= --fresh  # rerun every contact run (CAL_FLAGS= reuses reports/calibration/runs)
calibrate: $(STAMP)  ## rerun the decks' tuning scripts, check the decks' values (minutes)
	mkdir -p $(CAL)
	$(BIN)/python decks/tools/tune_nedo.py > $(CAL)/tune_nedo.out
	$(BIN)/python decks/tools/tune_vt.py > $(CAL)/tune_vt.out
	$(BIN)/python decks/tools/tune_train6.py > $(CAL)/tune_train6.out
	$(BIN)/python decks/tools/tune_train6_damping.py decks/train6.toml > $(CAL)/tune_train6_damping.out
	$(BIN)/python decks/tools/check_calibration.py $(CAL)
	$(BIN)/python decks/tools/calibrate_nedo_contact.py --out $(CAL) $(CAL_FLAGS) --check \
		> $(CAL)/calibrate_nedo_contact.out || (cat $(CAL)/calibrate_nedo_contact.out; exit 1)
	cat $(CAL)/calibrate_nedo_contact.out
	$(BIN)/python decks/tools/sensitivity.py --out $(CAL) > $(CAL)/sensitivity.out

bench: $(STAMP)  ## time every task (CPU, wall, us/step, load) into bench/results-*.json; compare with the last
	$(BIN)/python bench/bench.py

lint: $(STAMP)  ## ruff over the package and the tests
	$(BIN)/ruff check rotordrop_cli tests bench decks
	$(BIN)/ruff format --check rotordrop_cli tests bench

clean:  ## remove outputs (out/, reports/)
	rm -rf out reports
