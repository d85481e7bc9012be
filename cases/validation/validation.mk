# The validation campaigns: how the project checks itself (cases/validation/,
# VALIDATION.md). Included by the top-level Makefile, so every target runs from
# the repository root with its variables (PY, RUN, MPI, CASE_ARGS, setup):
#   make -j2 replay-validation | replay-ensemble | walls-validation | references
#   make bench
# Their results stay through `make clean`; `make clean-validation` removes them.

.PHONY: bench replay-validation replay-ensemble walls-validation references packed-bed \
	sensitivity sensitivity-points cells-hearth clean-validation

# Replay vs fully coupled (scaled heat capacity), recorded in cases/validation/VALIDATION.md.
VALIDATION_DIR ?= results/replay_validation
VALIDATION_ANGLES ?= 0 45 90
VALIDATION_CASES := $(foreach a,$(VALIDATION_ANGLES),$(VALIDATION_DIR)/beta$(a)_coupled/summary.json)
replay-validation: setup $(VALIDATION_CASES)
	$(PY) -m cases.validation.replay table $(VALIDATION_DIR)
$(VALIDATION_DIR)/beta%_coupled/summary.json: | setup
	$(PY) -m cases.validation.replay run --angle $* --out $(VALIDATION_DIR)
# More coupled realisations (seeds: primes > 10000) and the replay's own draws,
# then both tables: make -j2 replay-ensemble [ENSEMBLE_SEEDS="10007 10009"]
ENSEMBLE_SEEDS ?= 10007 10009 10037
ENSEMBLE_DRAWS ?= 12
ENSEMBLE_CASES := $(foreach a,$(VALIDATION_ANGLES),$(foreach s,$(ENSEMBLE_SEEDS),\
	$(VALIDATION_DIR)/beta$(a)_member$(s)/summary.json))
replay-ensemble: setup $(VALIDATION_CASES) $(ENSEMBLE_CASES)
	for a in $(VALIDATION_ANGLES); do \
	    $(PY) -m cases.validation.replay draws --angle $$a --count $(ENSEMBLE_DRAWS) \
	        --out $(VALIDATION_DIR) || exit 1; done
	$(PY) -m cases.validation.replay table $(VALIDATION_DIR)
$(ENSEMBLE_CASES): $(VALIDATION_DIR)/beta%/summary.json: | $(VALIDATION_CASES)
	$(PY) -m cases.validation.replay member --angle $(word 1,$(subst _member, ,$*)) \
	    --seed $(word 2,$(subst _member, ,$*)) --out $(VALIDATION_DIR)

# Fast walls against mesh walls: 10 revolutions at 45 and 90 deg with
# each deck, then results/walls/walls_comparison.csv (use -j2).
WALLS_ANGLES ?= 45 90
WALLS_CASES := $(foreach a,$(WALLS_ANGLES),$(foreach w,fast mesh,results/walls/$(w)_beta$(a)/summary.json))
walls-validation: setup $(WALLS_CASES)
	$(PY) -m cases.validation.walls table
results/walls/%/summary.json: | setup
	$(PY) -m cases.validation.walls run --walls $(word 1,$(subst _beta, ,$*)) \
	    --angle $(word 2,$(subst _beta, ,$*))

# The hearth with orientation-resolved particles (issue #28; VALIDATION.md, "The
# hearth with the gas layer's footprint" and "The hearth at 192 cells"): per
# angle the replayed loss case at CELLS_COARSE cells and at CELLS_FINE (cells
# in CELLS_FINE_SHELLS outer shells, the innermost one node), each its own
# coupled run of the same deck (the same mechanics: `cells_hearth resolution`
# checks the particles' places, before the table pairs the fine case with the
# coarse one's radial variant), the radial model on the coarse case's
# contacts, the camera of both, then the tables in $(CELLS_DIR):
# make -j2 cells-hearth [CELLS_ANGLES="0 45 90"].  Resumable: a stopped case
# continues from its replay's checkpoint when make runs again.  Cost here
# (session 26, beside one other run): the coarse case about 60 min, the fine
# one about 100 min of one core.
CELLS_DIR ?= results/cells_study
CELLS_ANGLES ?= 0 45 90
CELLS_COARSE ?= 48
CELLS_FINE ?= 192
CELLS_FINE_SHELLS ?= 9
# the sub-cycling (empty: the cells' default, parameters.THERMAL_EVERY_CELLS;
# the recorded 0 and 45 deg cases ran at CELLS_EVERY=100, VALIDATION.md
# "Sub-cycling the cells": the same to hundredths of a kelvin)
CELLS_EVERY ?=
CELLS_CASE = $(RUN) --angle $(1) --mode loss --minutes 100 --replay --dump-seconds 60 --mpi 1 \
	$(if $(CELLS_EVERY),--every $(CELLS_EVERY)) \
	$(if $(wildcard $(2)/params.json),--resume) --quiet --out $(2) $(CASE_ARGS)
CELLS_COARSE_RUNS := $(foreach a,$(CELLS_ANGLES),$(CELLS_DIR)/beta$(a)_loss_cells$(CELLS_COARSE))
CELLS_FINE_RUNS := $(foreach a,$(CELLS_ANGLES),$(CELLS_DIR)/beta$(a)_loss_cells$(CELLS_FINE))
cells-hearth: setup $(foreach r,$(CELLS_COARSE_RUNS) $(CELLS_FINE_RUNS),$(r)/thermogram/camera_curves.csv) \
		$(addsuffix _radial/summary.json,$(CELLS_COARSE_RUNS))
	for a in $(CELLS_ANGLES); do \
	    $(PY) -m cases.validation.cells_hearth resolution \
	        --coarse $(CELLS_DIR)/beta$${a}_loss_cells$(CELLS_COARSE) \
	        --fine $(CELLS_DIR)/beta$${a}_loss_cells$(CELLS_FINE) \
	        --out $(CELLS_DIR)/cells_resolution_beta$${a}.csv || exit 1; done
	$(PY) -m cases.validation.cells_hearth table \
	    --cells $(foreach a,$(CELLS_ANGLES),$(CELLS_DIR)/beta$(a)_loss_cells$(CELLS_COARSE) \
	        $(CELLS_DIR)/beta$(a)_loss_cells$(CELLS_FINE)) \
	    --radial $(foreach a,$(CELLS_ANGLES),$(CELLS_DIR)/beta$(a)_loss_cells$(CELLS_COARSE)_radial \
	        $(CELLS_DIR)/beta$(a)_loss_cells$(CELLS_COARSE)_radial) \
	    --out $(CELLS_DIR)/cells_hearth_table.csv
$(CELLS_DIR)/beta%_loss_cells$(CELLS_COARSE)/summary.json: | setup
	$(call CELLS_CASE,$*,$(CELLS_DIR)/beta$*_loss_cells$(CELLS_COARSE)) --cells $(CELLS_COARSE)
$(CELLS_DIR)/beta%_loss_cells$(CELLS_FINE)/summary.json: | setup
	$(call CELLS_CASE,$*,$(CELLS_DIR)/beta$*_loss_cells$(CELLS_FINE)) --cells $(CELLS_FINE) \
	    --cell-shells $(CELLS_FINE_SHELLS)
$(CELLS_DIR)/%_radial/summary.json: $(CELLS_DIR)/%/summary.json
	$(PY) -m cases.replay --from $(CELLS_DIR)/$* --mode loss --radial --quiet \
	    --out $(CELLS_DIR)/$*_radial
$(CELLS_DIR)/%/thermogram/camera_curves.csv: $(CELLS_DIR)/%/summary.json
	$(PY) -m postprocess thermogram $(CELLS_DIR)/$*
.SECONDARY: $(foreach r,$(CELLS_COARSE_RUNS) $(CELLS_FINE_RUNS),$(r)/summary.json) \
	$(addsuffix _radial/summary.json,$(CELLS_COARSE_RUNS))

BENCH_ARGS ?=
bench: setup
	$(PY) -m cases.validation.bench $(BENCH_ARGS)

# Fully coupled references at the real heat capacity, committed as
# statistics in cases/validation/reference (resumable: each run continues from
# its committed state), their replays from their own mechanics, the table:
# make -j2 references [REF_ANGLES="0 45 90"] [REF_MEMBERS="0 1 2"] [REF_MINUTES=10]
REF_ANGLES  ?= 0 45 90
REF_MEMBERS ?= 0 1 2
REF_MINUTES ?= 10
REF_RUNS    := $(foreach a,$(REF_ANGLES),$(foreach k,$(REF_MEMBERS),ref-beta$(a)-member$(k)))
.PHONY: $(REF_RUNS)
references: setup $(REF_RUNS)
	$(PY) -m cases.validation.reference table --until $(REF_MINUTES)
$(REF_RUNS): ref-beta%: setup
	$(PY) -m cases.validation.reference run --angle $(word 1,$(subst -member, ,$*)) \
	    --member $(word 2,$(subst -member, ,$*)) --minutes $(REF_MINUTES)
	$(PY) -m cases.validation.reference replays --angle $(word 1,$(subst -member, ,$*)) \
	    --member $(word 2,$(subst -member, ,$*)) --minutes $(REF_MINUTES)

# A packed bed's effective conductivity, touching-only against near_contact,
# against Zehner-Bauer-Schluender (glass and steel, three porosities; resumable:
# each run keeps its JSON): results/packed_bed/packed_bed.csv
PACKED_BED_ARGS ?=
packed-bed: setup
	$(PY) -m cases.validation.packed_bed table $(PACKED_BED_ARGS)

# The mechanics' sensitivity (issue #30, cases/validation/sensitivity.py): every
# point (angle x input x value, and each angle's control) not committed yet in
# cases/validation/sensitivity/, then the table: make -j2 sensitivity
# [SENSITIVITY_ANGLES="45 60 90"].  The point list comes from the module, once
# the venv exists (hence the second make).
SENSITIVITY_ANGLES ?= 45 60 90
SENSITIVITY_ROWS := cases/validation/sensitivity
sensitivity: setup
	$(MAKE) --no-print-directory sensitivity-points
	$(PY) -m cases.validation.sensitivity table
	$(PY) -m cases.validation.sensitivity figure
sensitivity-points: $(foreach pt,$(shell $(PY) -m cases.validation.sensitivity plan \
	--angles $(SENSITIVITY_ANGLES) 2>/dev/null),$(SENSITIVITY_ROWS)/$(pt).json)
$(SENSITIVITY_ROWS)/%.json: | setup
	$(PY) -m cases.validation.sensitivity point $*

# Where the campaigns write (their modules' defaults): the replay validation and
# its ensemble, the walls, the bench, the references (runs, their replays, the
# table and the figure), the orientation convergence (python -m
# cases.validation.orientation), the packed bed, the replay settings through the
# whole pipeline (reference pipeline) and the branched beds' decorrelation
# (python -m cases.validation.branching), the sensitivity's runs. `make clean` keeps these paths, this
# removes them.
VALIDATION_RESULTS := $(VALIDATION_DIR) results/walls results/bench results/reference \
	results/reference_replay results/reference_validation.csv \
	results/reference_distributions.png results/orientation results/packed_bed \
	results/reference_pipeline results/branching results/sensitivity \
	results/reference_calibrated results/reference_replay_calibrated \
	results/reference_pipeline_calibrated results/reference_validation_calibrated.csv \
	results/spread.csv $(CELLS_DIR)
clean-validation:
	rm -rf $(VALIDATION_RESULTS)
	@rmdir results 2>/dev/null || true
