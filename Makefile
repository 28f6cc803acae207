# mrseat: every target sets up what it needs first, in layers (tools/setup-system.sh):
#   demo, setup: the core layer (cmake, a C compiler, make, Python's venv) and pip install -e .
#   test, test-fast, bench: also the test layer (the ARM compiler, clang, QEMU, cppcheck) and the [test] extra
PY      ?= python3
VENV    ?= .venv
BIN      = $(VENV)/bin
CORE     = $(VENV)/.installed-core
FULL     = $(VENV)/.installed-test

.PHONY: demo test test-fast bench setup clean

demo: $(CORE)
	$(BIN)/mrseat demo

# -n auto: one pytest worker a core (pytest-xdist), worksteal: a worker that is done takes the others' tests
test: $(FULL)
	$(BIN)/python -m pytest -n auto --dist worksteal

test-fast: $(FULL)
	$(BIN)/python -m pytest -n auto --dist worksteal -m "not slow"

bench: $(FULL)
	$(BIN)/python tools/bench/bench_loop.py

setup: $(CORE)

C_SOURCES := $(shell find firmware -name "*.[ch]" -o -name CMakeLists.txt) src/mrseat/_ffi_build.py

$(CORE): pyproject.toml CMakeLists.txt $(C_SOURCES)
	bash tools/setup-system.sh core
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -e .
	touch $(CORE)

$(FULL): $(CORE)
	bash tools/setup-system.sh test
	$(BIN)/python -m pip install -e '.[test]'
	touch $(FULL)

clean:
	rm -rf build $(VENV) .pytest_cache .hypothesis
