# Thermal DEM of a multiple-hearth-furnace floor on Debian's LIGGGHTS 3.8.0.
# `make test` and `make demo` install what they need (see README.md).

SHELL      := /bin/bash
PYTHON_SYS ?= python3
VENV       := .venv
PY         := $(VENV)/bin/python
BUILD      := build
LAUNCHER   := $(BUILD)/liggghts-hearth
NPROC      ?= 2

export OMPI_ALLOW_RUN_AS_ROOT := 1
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM := 1
export OMPI_MCA_rmaps_base_oversubscribe := 1

.PHONY: setup system-packages venv build test test-cpp test-python clean help

help:
	@echo "make setup   install Debian packages, create .venv, build $(LAUNCHER)"
	@echo "make test    setup if needed, then C++ unit tests (ctest) and pytest"
	@echo "make clean   remove build products and generated results"

setup: system-packages venv build

system-packages:
	@bash tools/setup-system.sh

# The venv is rebuilt only when the lock file changes.
venv: $(VENV)/.installed
$(VENV)/.installed: requirements.lock
	@test -x $(PY) || $(PYTHON_SYS) -m venv $(VENV)
	$(PY) -m pip install -q --disable-pip-version-check -r requirements.lock
	@touch $@

build: system-packages
	@test -f $(BUILD)/build.ninja || cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release > /dev/null
	@cmake --build $(BUILD) --parallel $(NPROC)

test: setup
	$(MAKE) --no-print-directory test-cpp test-python

test-cpp:
	cd $(BUILD) && ctest --output-on-failure

test-python:
	$(PY) -m pytest -q tests

clean:
	rm -rf $(BUILD) results .pytest_cache
	find . -name __pycache__ -type d -prune -not -path "./$(VENV)/*" -exec rm -rf {} +
