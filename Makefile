# Quick start: `make demo` installs btsynth and runs it on the bundled GoBot model;
# `make test` installs it with its test dependencies and runs the tests a change needs
# (all but the slow ones); `make check` runs the slow ones too: it is what CI runs.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin

.PHONY: demo test check reproduce install bench clean

$(BIN)/btsynth: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $@

install: $(BIN)/btsynth

demo: install
	mkdir -p out
	$(BIN)/btsynth compile domains/gobot.ppddl -o out/gobot.xml --report out/gobot.json
	$(BIN)/btsynth compile domains/gobot.ppddl --stop-after tree
	$(BIN)/btsynth simulate table out/gobot.xml domains/gobot_session.jsonl
	$(BIN)/btsynth simulate gobot out/gobot.xml --duration 8 --seed 1 --svg out/gobot_run.svg

test: install
	$(BIN)/python -m pytest -q -n auto -m "not slow and not reproduce"

check: install
	$(BIN)/python -m pytest -q -n auto -m "not reproduce"

reproduce: install
	$(BIN)/python -m pytest -q -m reproduce

bench: install
	$(BIN)/python bench/parse_corpus.py

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .hypothesis
