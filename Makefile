# Thermal DEM of a multiple-hearth-furnace floor on Debian's LIGGGHTS 3.8.0.
# `make test` and `make demo` install what they need (see README.md).
# This file holds the product's targets; the validation campaigns (how the
# project checks itself) are in cases/validation/validation.mk, included below.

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

.PHONY: setup system-packages venv build test test-cpp test-python lint format-check clean help \
        case study submit-study rfsa rfsa-table demo continuous multilayer

# One case: make case ANGLE=45 MODE=loss MINUTES=100 [MPI=1] [CASE_ARGS=...]
ANGLE   ?= 45
MODE    ?= loss
MINUTES ?= 100
MPI     ?= 1
ANGLES  := 0 15 30 45 60 75 90
MODES   := adiabatic loss
CASE_ARGS ?=
RUN     := $(PY) -m cases.run

# RFSA sweep (mechanics-focused): the paper reads RFSA after 35 revolutions.
RFSA_REVOLUTIONS ?= 35
RFSA_MINUTES = $(shell $(PY) -c "from cases.parameters import ROTATION_PERIOD as T; print($(RFSA_REVOLUTIONS)*T/60)")
RFSA_DIR ?= results/rfsa
RFSA_LAST ?= 5
# empty: straight top view; a height [m]: pinhole camera on the axis (postprocess/README.md)
RFSA_CAMERA ?=

help:
	@echo "make setup   install Debian packages, create .venv, build $(LAUNCHER)"
	@echo "make test    setup if needed, then lint (ruff, clang-format), C++ unit tests (ctest) and pytest"
	@echo "make lint    ruff over the Python sources (pyproject.toml [tool.ruff])"
	@echo "make format-check   clang-format-14 --dry-run --Werror over liggghts_plugin and its C++ tests (.clang-format)"
	@echo "make demo    the main job: a default case with summary and plots in results/demo"
	@echo "make case ANGLE=45 MODE=loss MINUTES=100 [MPI=n]   one run in results/beta<ANGLE>_<MODE>; make case CASE=FILE.toml: a case file"
	@echo "make study   all angles x both modes, 100 min, replay (use -j2); make rfsa: RFSA sweep + table"
	@echo "make submit-study [SUBMIT_ARGS=--dry-run]   the study as a SLURM job array (cases/submit.py)"
	@echo "make replay-validation   replay vs fully coupled at 0, 45, 90 deg (use -j2)"
	@echo "make replay-ensemble     more coupled realisations and replay draws, vs their mean"
	@echo "make bench   wall and thermal-model cost ratios on the real deck (results/bench)"
	@echo "make walls-validation    fast vs mesh walls: RFSA, contact statistics (use -j2)"
	@echo "make continuous   fed floors: hold-up, residence times, discharge temperatures (use -j2)"
	@echo "make multilayer   1-3 layer beds, loss over all / exposed particles, curves per layer"
	@echo "make cells-hearth  the hearth at 48 and 192 cells against radial, the camera, 192 - 48 (use -j2; resumes)"
	@echo "make references   coupled real-time references, their replays, the table (use -j2; resumes)"
	@echo "make packed-bed   a packed bed's k_eff, touching-only vs near_contact, against ZBS (resumes)"
	@echo "make sensitivity  the mechanics' inputs one at a time: RFSA and heap persistence (use -j2; resumes)"
	@echo "make clean   remove build/ and the product's results; keeps the validation campaigns' results"
	@echo "make clean-validation   remove the validation campaigns' results (results/replay_validation, walls, bench, reference*, orientation, packed_bed, cells_study)"

setup: system-packages venv build

system-packages:
	@bash tools/setup-system.sh

# The venv is rebuilt only when the lock file changes. The lock is installed
# by uv (pinned here, from PyPI into the venv): from its cache it takes a
# second where pip takes most of a minute; pip installs it where uv cannot.
UV_VERSION := 0.13.8
UV         := $(VENV)/bin/uv
venv: $(VENV)/.installed
$(VENV)/.installed: requirements.lock
	@test -x $(PY) || $(PYTHON_SYS) -m venv $(VENV)
	@if $(PY) -m pip install -q --disable-pip-version-check uv==$(UV_VERSION) && \
	    $(UV) pip install -q --python $(PY) -r requirements.lock; then :; else \
	    echo "venv: uv failed, installing requirements.lock with pip"; \
	    $(PY) -m pip install -q --disable-pip-version-check -r requirements.lock; fi
	@touch $@

# The product's programs only; the C++ unit tests are built by test-cpp.
build: system-packages
	@test -f $(BUILD)/build.ninja || cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release > /dev/null
	@cmake --build $(BUILD) --parallel $(NPROC) --target liggghts-hearth hearth-replay

test: setup
	$(MAKE) --no-print-directory lint format-check test-cpp test-python

test-cpp: build
	@cmake --build $(BUILD) --parallel $(NPROC) --target hearth_unit_tests
	cd $(BUILD) && ctest --output-on-failure

test-python:
	$(PY) -m pytest -q tests

# Python lint: ruff (pinned in requirements.lock) with the configuration in
# pyproject.toml, over every Python file of the repository (ruff skips what
# .gitignore names: .venv, build/, results/).
RUFF := $(VENV)/bin/ruff
lint: venv
	$(RUFF) check

# C++ format: the style of .clang-format, with the clang-format major version
# of tools/system-packages.txt (another version formats otherwise).
CLANG_FORMAT ?= clang-format-14
FORMAT_SOURCES = $(shell find liggghts_plugin tests/liggghts_plugin -name '*.h' -o -name '*.cpp' | LC_ALL=C sort)
format-check: system-packages
	@test -f .clang-format || { echo "format-check: no .clang-format at the top level"; exit 1; }
	$(CLANG_FORMAT) --dry-run --Werror $(FORMAT_SOURCES)

# make case [ANGLE=45 MODE=loss MINUTES=100 MPI=1], or make case CASE=FILE.toml (a
# case file, cases/casefile.py: its values, then CASE_ARGS over them)
CASE ?=
case: setup
	$(if $(CASE),$(RUN) --case $(CASE) $(CASE_ARGS),$(RUN) --angle $(ANGLE) --mode $(MODE) --minutes $(MINUTES) --mpi $(MPI) $(CASE_ARGS))

# The paper's study, 7 angles x 2 modes x 100 min, with the steady-state
# replay (cases/replay.py): each angle's loss case runs the mechanics (coupled
# until steady, then the recorded window), its adiabatic case replays the same
# recordings with no loss term (python -m cases.replay).  Brute force, about a
# day per case: make case.  Each case is a file target, so `make -j2 study`
# runs two angles at a time and a finished case is not run again. Every case
# waits for setup (| setup): with -j2 it would otherwise start before the build.
STUDY_DIR  ?= results/study
STUDY_CASES := $(foreach m,$(MODES),$(foreach a,$(ANGLES),$(STUDY_DIR)/beta$(a)_$(m)/summary.json))
# ... and with STUDY_MATCHED=1 each loss case again with the rank-matched
# assignment of particles to recorded histories: how much sigma depends on
# that modelling choice (settled against the coupled references: matched
# freezes exposures, sigma 2-3 times too large; cases/validation/VALIDATION.md),
# one more 100-minute replay per angle.
STUDY_MATCHED ?= 0
ifeq ($(STUDY_MATCHED),1)
STUDY_CASES += $(foreach a,$(ANGLES),$(STUDY_DIR)/beta$(a)_loss_matched/summary.json)
endif
study: setup $(STUDY_CASES)
	$(PY) -m postprocess study-table $(STUDY_DIR)
$(STUDY_DIR)/beta%_loss/summary.json: | setup
	$(RUN) --angle $* --mode loss --minutes $(MINUTES) --mpi $(MPI) --quiet --replay \
	    --out $(STUDY_DIR)/beta$*_loss $(CASE_ARGS)
$(STUDY_DIR)/beta%_loss_matched/summary.json: $(STUDY_DIR)/beta%_loss/summary.json
	$(PY) -m cases.replay --from $(STUDY_DIR)/beta$*_loss --mode loss --assignment matched \
	    --quiet --out $(STUDY_DIR)/beta$*_loss_matched
$(STUDY_DIR)/beta%_adiabatic/summary.json: $(STUDY_DIR)/beta%_loss/summary.json
	$(PY) -m cases.replay --from $(STUDY_DIR)/beta$*_loss --mode adiabatic --quiet \
	    --out $(STUDY_DIR)/beta$*_adiabatic

# The study on a cluster: one SLURM job array task per angle, each making that
# angle's three files above, then `make study` for the table (cases/submit.py;
# SUBMIT_ARGS="--dry-run" writes the job scripts and prints what it would submit).
SUBMIT_ARGS ?=
submit-study: venv
	$(PY) -m cases.submit --study-dir $(STUDY_DIR) --mpi $(MPI) --angles $(ANGLES) $(SUBMIT_ARGS)

RFSA_CASES := $(foreach a,$(ANGLES),$(RFSA_DIR)/beta$(a)/summary.json)
rfsa: setup $(RFSA_CASES)
	$(MAKE) --no-print-directory rfsa-table
$(RFSA_DIR)/beta%/summary.json: | setup
	$(RUN) --angle $* --mode adiabatic --minutes $(RFSA_MINUTES) --mpi $(MPI) --quiet \
	    --dump-seconds 1.875 --vtk-seconds 37.5 --restart-seconds 30 --out $(RFSA_DIR)/beta$* $(CASE_ARGS)
rfsa-table:
	$(PY) -m postprocess rfsa-table $(RFSA_DIR) --last-revolutions $(RFSA_LAST) \
	    $(if $(RFSA_CAMERA),--camera-height $(RFSA_CAMERA)) \
	    --out $(RFSA_DIR)/rfsa_table$(if $(RFSA_CAMERA),_camera$(RFSA_CAMERA)).csv

# The paper's main case over its full 100 minutes, with the steady-state replay
# of a 6-revolution window: the shortest that meets the references' criterion at
# 45 deg (to 10 min against the ensemble, to 30 min against member 0); the study
# keeps cases/replay.py's 8, which 90 deg needs (cases/validation/VALIDATION.md,
# "The study's coupled cost").
DEMO_WINDOW_REVOLUTIONS := 6
DEMO_ARGS ?= --case cases/paper.toml --mpi 2 --vtk-seconds 3.75 \
    --window-revolutions $(DEMO_WINDOW_REVOLUTIONS)
demo: setup
	$(RUN) $(DEMO_ARGS) --out results/demo
	$(PY) -m postprocess report results/demo

# Everything in results/ but the validation campaigns' results
# (VALIDATION_RESULTS, cases/validation/validation.mk: make clean-validation).
clean:
	rm -rf $(BUILD) .pytest_cache
	@if [ -d results ]; then \
	    find results -mindepth 1 -maxdepth 1 $(foreach p,$(VALIDATION_RESULTS),-not -path '$(p:%/=%)') \
	        -exec rm -rf {} + ; \
	    rmdir results 2>/dev/null || echo "clean: kept validation results in results/ (make clean-validation)"; \
	fi
	find . -name __pycache__ -type d -prune -not -path "./$(VENV)/*" -exec rm -rf {} +

# Continuous operation: fed floors, fully coupled, one per angle:
# make -j2 continuous [FED_ANGLES="30 45 60 90"] [FEED_RATE=5] [FED_RPM=8] [FED_MINUTES=4]
# then per run continuous.csv, holdup.png, residence.png, and the table with
# its figure (continuous_table_<tag>.csv, _figure.png); FED_RPM names the run
# only when given (beta45_feed5_rpm12)
FED_DIR     ?= results/continuous
FED_ANGLES  ?= 30 45 60 90
FEED_RATE   ?= 5
FED_RPM     ?=
FED_MINUTES ?= 4
FED_TAG     := feed$(FEED_RATE)$(if $(FED_RPM),_rpm$(FED_RPM))
FED_RUNS    := $(foreach a,$(FED_ANGLES),$(FED_DIR)/beta$(a)_$(FED_TAG))
continuous: setup $(addsuffix /continuous.csv,$(FED_RUNS))
	$(PY) -m postprocess continuous-table $(FED_RUNS) --out $(FED_DIR)/continuous_table_$(FED_TAG).csv
$(FED_DIR)/beta%_$(FED_TAG)/continuous.csv: | setup
	$(RUN) --angle $* --mode loss --minutes $(FED_MINUTES) --feed-rate $(FEED_RATE) --quiet \
	    $(if $(FED_RPM),--rpm $(FED_RPM)) --dump-seconds 30 --vtk-seconds 600 --restart-seconds 30 \
	    $(if $(wildcard $(FED_DIR)/beta$*_$(FED_TAG)/restart/*.restart),--resume) \
	    --out $(FED_DIR)/beta$*_$(FED_TAG) $(CASE_ARGS)
	$(PY) -m postprocess continuous $(FED_DIR)/beta$*_$(FED_TAG)

# Multilayer batch beds: per layer count one replayed case with the
# loss term over the exposed particles (its recordings hold the exposure), the
# same mechanics replayed with the loss over all, each with its layer curves:
# make -j2 multilayer [ML_LAYERS="1 2 3"] [ML_ANGLE=45] [ML_MINUTES=100] [ML_REALISATIONS=1]
# One bed's window (not the study's three): 1,818 spheres run about 1,800
# steps/s on one core, so each further bed costs about 20 minutes.
ML_DIR     ?= results/multilayer
ML_LAYERS  ?= 1 2 3
ML_ANGLE   ?= 45
ML_MINUTES ?= 100
ML_REALISATIONS ?= 1
ML_RUNS    := $(foreach l,$(ML_LAYERS),$(ML_DIR)/beta$(ML_ANGLE)_layers$(l))
multilayer: setup $(foreach r,$(ML_RUNS),$(r)_exposed/layers.csv $(r)_all/layers.csv)
	$(PY) -m postprocess layers-figure $(foreach r,$(ML_RUNS),$(r)_all $(r)_exposed) \
	    --out $(ML_DIR)/multilayer_beta$(ML_ANGLE).png
	$(PY) -m postprocess layers-table $(foreach r,$(ML_RUNS),$(r)_all $(r)_exposed) \
	    --out $(ML_DIR)/multilayer_beta$(ML_ANGLE)_table.csv
$(ML_DIR)/beta$(ML_ANGLE)_layers%_exposed/summary.json: | setup
	$(RUN) --angle $(ML_ANGLE) --mode loss --minutes $(ML_MINUTES) --replay --layers $* \
	    --loss-share exposed --window-realisations $(ML_REALISATIONS) --quiet \
	    --out $(ML_DIR)/beta$(ML_ANGLE)_layers$*_exposed $(CASE_ARGS)
$(ML_DIR)/beta$(ML_ANGLE)_layers%_all/summary.json: $(ML_DIR)/beta$(ML_ANGLE)_layers%_exposed/summary.json
	$(PY) -m cases.replay --from $(ML_DIR)/beta$(ML_ANGLE)_layers$*_exposed --mode loss \
	    --loss-share all --quiet --out $(ML_DIR)/beta$(ML_ANGLE)_layers$*_all
.SECONDARY: $(foreach r,$(ML_RUNS),$(r)_exposed/summary.json $(r)_all/summary.json)
$(ML_DIR)/%/layers.csv: $(ML_DIR)/%/summary.json
	$(PY) -m postprocess layers $(ML_DIR)/$*

# The validation campaigns: replay-validation, replay-ensemble, walls-validation,
# bench, references, clean-validation.
include cases/validation/validation.mk
