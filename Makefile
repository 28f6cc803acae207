# mrseat: every target sets up what it needs first (system packages, .venv, the editable install).
PY      ?= python3
VENV    ?= .venv
BIN      = $(VENV)/bin
STAMP    = $(VENV)/.installed

.PHONY: demo test test-fast bench setup clean

demo: $(STAMP)
	$(BIN)/mrseat demo

test: $(STAMP)
	$(BIN)/python -m pytest

test-fast: $(STAMP)
	$(BIN)/python -m pytest -m "not slow"

bench: $(STAMP)
	$(BIN)/python tools/bench/bench_simulate.py

setup: $(STAMP)

C_SOURCES := $(shell find firmware -name "*.[ch]" -o -name CMakeLists.txt) host/mrseat/_ffi_build.py

$(STAMP): pyproject.toml CMakeLists.txt $(C_SOURCES)
	bash tools/setup-system.sh
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -e '.[test]'
	touch $(STAMP)

clean:
	rm -rf build $(VENV) .pytest_cache .hypothesis
