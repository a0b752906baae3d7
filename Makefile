# Intruder drag in a granular bed: shapes -> bed -> YADE runs -> analysis -> figures.
# PROFILE selects $(CONFIG_DIR)/<PROFILE>.yaml (CONFIG_DIR=configs); results go to $(RESULTS)/<PROFILE>/ (RESULTS=results).
# RUN_PREFIX wraps every YADE run (e.g. RUN_PREFIX="srun -c 16" on a cluster).

PROFILE    ?= quick
# the order runs start in: slowest first (the cores end together) or cheapest first (a sweep longer
# than a session: stopped early, it has the fast points of every shape)
RUN_ORDER  ?= slowest
# a kept folder (e.g. reference/held_figure3) each run is kept in as it finishes (kept.keep, one
# make at a time under a lock): a sweep longer than a session loses nothing when the machine goes
KEEP_EACH  ?=
RUN_PREFIX ?=
YADE       ?= yade
PYBOOT     ?= python3
VENV       := .venv
PY         := $(VENV)/bin/python
RESULTS    ?= results
CONFIG_DIR ?= configs
# where the tests build the ci profile's inputs (empty: a folder under the system's temporary
# directory, tests/conftest.py; TEST_RESULTS=results reuses the checkout's results/)
TEST_RESULTS ?=
R          := $(RESULTS)/$(PROFILE)
CONFIG     := $(R)/config.json
SUB        := $(MAKE) --no-print-directory PROFILE=$(PROFILE)
# the Python-driven studies (validate, inbed, benchmark, convergence) build their solver commands in
# analysis/solver.py from these, so RUN_PREFIX wraps their runs as it wraps `make runs`
export YADE RUN_PREFIX
# a YADE batch run: YADE imported as a module under its own python3 (yade_scripts/batch.py), so it
# opens no network port; built by analysis/solver.py, read when a recipe runs (after setup)
YADE_BATCH  = $(shell $(PY) -m analysis.solver)
# ... and write where make does (analysis.config.results_root)
export INTRUDER_RESULTS := $(abspath $(RESULTS))
# runs are independent: the verbs below run JOBS of them at once, nproc / drag.threads by
# default, so runs do not oversubscribe the cores (override: JOBS=1)
JOBS       ?= $(shell n=$$(( $$(nproc) / $(THREADS) )); [ $$n -ge 1 ] && echo $$n || echo 1)

.DEFAULT_GOAL := help
.DELETE_ON_ERROR:
.SECONDARY:
.PHONY: claims numbers topinertia paperbox-long help setup setup-venv setup-liggghts setup-slurm config shapes figure2 bed runs seed keep figure3 figures scenes noise fields paperscene test test-fast benchmark convergence mesh travel paperbox validate inbed edgesweep clean

## help: list the targets (default)
help:
	@echo "Targets (PROFILE=$(PROFILE); results in $(R)/):"
	@awk '/^## /{sub(/^## /,"  "); print}' $(MAKEFILE_LIST)

# need: install the Debian packages $(2) with apt-get unless the commands $(1) are all on PATH,
# saying what it installs and why; an error names what is still missing after it
define need
@missing=""; for c in $(1); do command -v $$c >/dev/null || missing="$$missing $$c"; done; \
if [ -n "$$missing" ]; then echo "installing Debian's $(2) with apt-get (not on PATH:$$missing)"; \
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $(2) >/dev/null; \
  for c in $(1); do command -v $$c >/dev/null || { echo "error: $$c is not on PATH after apt-get install $(2); install it by hand" >&2; exit 1; }; done; fi
endef

## setup: what the pipeline needs: yade (apt, when missing) and setup-venv
setup: setup-venv
	$(call need,$(YADE),yade)

## setup-venv: the pinned .venv and a C compiler for the single contact's kernel (apt, when missing), no YADE: what test-fast needs
setup-venv: $(VENV)/.installed
	$(call need,cc,gcc libc6-dev)
	@$(PY) -c "from dragcore import surface_kernel as k; k.build()"

## setup-liggghts: LIGGGHTS and Open MPI (apt, when missing), for validate, benchmark and paperbox
setup-liggghts: setup
	$(call need,liggghts mpirun,liggghts openmpi-bin)

## setup-slurm: SLURM and munge (apt, when missing), for the single-node SLURM test only
setup-slurm: setup
	$(call need,srun munged,slurm-wlm munge)

$(VENV)/.installed: requirements.txt pyproject.toml
	$(PYBOOT) -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	$(VENV)/bin/pip install -q -r requirements.txt
	$(VENV)/bin/pip install -q --no-deps -e .
	touch $@

## config: validate the profile and write its effective config (JSON)
config: setup-venv
	@$(SUB) $(CONFIG)

# config.json plus one stamp per stage (config.shapes/bed/runs.json), each rewritten only when
# the keys that stage reads change (analysis/config.py STAGE_KEYS)
$(CONFIG): $(CONFIG_DIR)/*.yaml analysis/config.py
	$(PY) -m analysis.config --profile $(PROFILE) --config-dir $(CONFIG_DIR) --out $@
$(R)/config.%.json: $(CONFIG) ;

# ---- everything below needs the venv and a valid config (entered via the verbs above) ----
ifneq ($(wildcard $(PY)),)
SHAPES := $(shell $(PY) -m analysis.config --profile $(PROFILE) --config-dir $(CONFIG_DIR) --print shapes 2>/dev/null)
RUNS   := $(shell $(PY) -m analysis.config --profile $(PROFILE) --config-dir $(CONFIG_DIR) --print runs --order $(RUN_ORDER) 2>/dev/null)
endif
STLS      := $(SHAPES:%=$(R)/shapes/%.stl)
RUN_METAS := $(RUNS:%=$(R)/runs/%/meta.json)
# RUN_MATCH: only the runs whose folder contains it (e.g. /x0_y0/, one realisation): two makes on
# disjoint sets share the cores without racing for a run
ifneq ($(RUN_MATCH),)
RUN_METAS := $(foreach r,$(RUN_METAS),$(if $(findstring $(RUN_MATCH),$(r)),$(r)))
endif
BED       := $(R)/bed/bed.txt
# the bed the runs drive through: the built one, or it tiled as drag.tiles asks (read when a recipe runs)
TILED      = $(if $(wildcard $(CONFIG)),$(shell $(PY) -c "import json;t=json.load(open('$(CONFIG)'))['drag'].get('tiles', [1, 1]);print('' if t==[1,1] else 'tiled_%dx%d' % tuple(t))"))
DRAG_BED   = $(if $(TILED),$(R)/bed/$(TILED)/bed.txt,$(BED))
THREADS    = $(shell $(PY) -c "import json;print(json.load(open('$(CONFIG)'))['drag']['threads'])")
# the bed is built once, before any run: give it every core unless told otherwise
BED_THREADS ?= $(shell nproc)

## shapes: build the profile's intruder grid (STL + JSON sidecars)
shapes: config
	@$(SUB) _shapes
_shapes: $(STLS)
$(R)/shapes/%.stl: $(R)/config.shapes.json $(wildcard shapegen/*.py)
	$(PY) -m shapegen --config $(CONFIG) --name $* --out $(R)/shapes

## figure2: picture of the shape grid
figure2: config
	@$(SUB) $(R)/figures/figure2.png
$(R)/figures/figure2.png: $(STLS) analysis/figure2.py
	$(PY) -m analysis.figure2 --config $(CONFIG) --shapes $(R)/shapes --out $@

## bed: pour, compress and fix the profile's bed (YADE), with its picture bed.png; a kept bed of the same bed keys (BED_FROM, default reference/beds) is copied instead (BED_FROM= builds it)
# A kept bed is one fixed build (builds at two threads are not bitwise reproducible), with its
# provenance in its bed_summary.json; kept/bedseed.py verifies it before copying.
BED_FROM ?= reference/beds
bed: config
	@$(SUB) $(R)/bed/bed.png
$(BED): $(R)/config.bed.json yade_scripts/bed.py dragcore/bedfile.py yade_scripts/common.py
	@rc=3; [ -z "$(BED_FROM)" ] || { $(PY) -m kept.bedseed --config $(CONFIG) --out $(R)/bed --from $(BED_FROM); rc=$$?; }; \
	if [ $$rc -eq 3 ]; then command -v $(YADE) >/dev/null || { echo "error: building the bed needs YADE ($(YADE) is not on PATH): make setup installs it" >&2; exit 1; }; \
	  $(RUN_PREFIX) $(YADE_BATCH) -j$(BED_THREADS) yade_scripts/bed.py $(CONFIG) $(R)/bed; \
	else exit $$rc; fi
$(R)/bed/bed.png: $(BED) analysis/bedplot.py
	$(PY) -m analysis.bedplot $(R)/bed/bed_summary.json $@

## runs: every (shape, velocity, realisation) drag run of the profile, runs/<shape>/v<v>/x<sx>_y<sy>/ (make -j N runs N at once; KEEP_EACH=reference/<p>_figure3 keeps each run there as it finishes)
runs: setup config
	@$(SUB) -j$(JOBS) _inputs
	@$(SUB) -j$(JOBS) _runs
_runs: $(RUN_METAS)
# The verbs make the bed and the shapes (_inputs) before the runs, in a make of their own (whose
# STLS is expanded with the venv present): with them still pending, make -j started the runs in
# the order their inputs finished, not in run_list's (measured on a fresh clone: it started the 0.3 m/s
# runs first), and the slowest-first order is what keeps the last minutes from running on one core.
_inputs: $(DRAG_BED) $(STLS)
$(R)/bed/tiled_%/bed.txt: $(BED) dragcore/bedfile.py analysis/tilebed.py
	$(PY) -m analysis.tilebed $(BED) $@ $(subst x, ,$*)
# each run depends on its own shape's STL (the stem's first component), through secondary expansion
.SECONDEXPANSION:
$(R)/runs/%/meta.json: $$(DRAG_BED) $(R)/config.runs.$$(word 2,$$(subst /, ,$$*)).json dragcore/steady.py yade_scripts/drag.py yade_scripts/common.py \
                       yade_scripts/contacts.py dragcore/intruder_contact.py dragcore/surface_kernel.c dragcore/surface_kernel.py \
                       $$(R)/shapes/$$(firstword $$(subst /, ,$$*)).stl
	$(RUN_PREFIX) $(YADE_BATCH) -j$(THREADS) yade_scripts/drag.py $(CONFIG) $(DRAG_BED) $(R)/shapes/$(word 1,$(subst /, ,$*)).stl \
	  $(patsubst v%,%,$(word 2,$(subst /, ,$*))) $(R)/runs/$* \
	  --shift-dp $(patsubst x%,%,$(word 1,$(subst _, ,$(word 3,$(subst /, ,$*))))) \
	  --shift-y-dp $(patsubst y%,%,$(word 2,$(subst _, ,$(word 3,$(subst /, ,$*)))))
	@$(PY) -m analysis.sweep $(CONFIG) $(R) --jobs $(JOBS)
	@$(if $(KEEP_EACH),flock $(R)/.keep.lock sh -c '$(PY) -m kept.keep --results $(R) --to $(KEEP_EACH) && $(PY) -m kept.claims $(KEEP_EACH) --only figure3')

## seed: copy kept runs of the same run config into the profile instead of recomputing them (SEED_FROM: kept folders, default quick's kept sweep; after the bed) -> runs/seeded.csv
SEED_FROM ?= reference/quick_figure3
seed: config
	@$(SUB) _inputs
	$(PY) -m kept.seed --config $(CONFIG) --results $(R) --from $(SEED_FROM)

## keep: keep the profile's sweep (config, bed summary, figures, summary, the runs computed here) in KEEP_TO (default reference/<p>_figure3); make seed copies them back
KEEP_TO ?= reference/$(PROFILE)_figure3
keep: config
	$(PY) -m kept.keep --results $(R) --to $(KEEP_TO)

## figure3: F_d histories and mean drag against velocity (the headline result)
figure3: setup config
	@$(SUB) -j$(JOBS) _inputs
	@$(SUB) -j$(JOBS) $(R)/figures/figure3.png
	@echo "figure 3 written to $(R)/figures/figure3.png (and .pdf, table figure3.csv)"
$(R)/figures/figure3.png: $(RUN_METAS) $(wildcard analysis/*.py)
	$(PY) -m analysis.figures --config $(CONFIG) --results $(R) --only figure3

## figures: figures 2 to 5, their tables and results/<profile>/summary.md
figures: setup config
	@$(SUB) -j$(JOBS) _inputs
	@$(SUB) -j$(JOBS) $(R)/summary.md
$(R)/summary.md: $(RUN_METAS) $(R)/figures/figure2.png $(wildcard analysis/*.py)
	$(PY) -m analysis.figures --config $(CONFIG) --results $(R)

## scenes: the paper's claims in the pressure-held and the fixed-layer scenes side by side (SCENES: LABEL=folder pairs, each folder with a summary.md; labels without spaces) -> $(RESULTS)/scenes.md
SCENES ?= held=reference/quick-held_figure3 fixed-layers=reference/quick-r2_figure3
scenes: setup
	$(PY) -m studies.scenes $(foreach s,$(SCENES),--scene $(s)) --out $(RESULTS)

## topinertia: the sphere's drag against the top boundary's inertia, free surface to fixed layer, from the kept quick, quick-held and quick-layer convergence studies -> reference/topinertia/topinertia.md
topinertia: setup
	$(PY) -m studies.topinertia

## noise: realisations each shape needs to be told from the sphere at 3 combined SE, and whether a longer window would do, from the profile's finished runs (NOISE_FROM: another sweep folder) -> <folder>/noise/noise.md
NOISE_FROM ?= $(R)
noise: setup
	$(PY) -m studies.noise --results $(NOISE_FROM) $(NOISE_ARGS)

## fields: local fields around the intruder (solid fraction, velocity, stress; the drag by surface region and contact state; the box over the travel) from runs with field snapshots of the sphere and the roughest shape at 0.1, 1, 3 m/s (FIELDS_ARGS: e.g. --beside quick) -> results/<p>/fields/fields.md
fields: setup config
	@$(SUB) $(BED) $(STLS)
	$(PY) -m studies.fields --profile $(PROFILE) --jobs $(JOBS) $(FIELDS_ARGS)

## claims: every kept sweep's summary.md and Figures 3-5 rewritten from its kept runs under the current verdict rules (nothing rerun), then the paper box's and the scenes side by side
CLAIMS_SWEEPS ?= reference/quick_figure3 reference/quick-held_figure3
claims: setup
	$(foreach s,$(CLAIMS_SWEEPS),$(PY) -m kept.claims $(s) &&) true
	$(PY) -m kept.claims reference/quick-r2_figure3 --also reference/quick_figure3
	@$(MAKE) --no-print-directory paperscene
	$(PY) -m studies.scenes $(foreach s,$(SCENES),--scene $(s)) --out reference/quick-held_figure3

## numbers: the README's and the manual's numbers about kept results rewritten from the kept files (studies/numbers.py PAGES; make claims first when the rules changed)
numbers: setup
	$(PY) -m studies.numbers

## paperscene: the paper's claims in its own box from the kept paper-box runs in LIGGGHTS (PAPER_STUDIES: kept study folders), then beside the kept quick sweeps' -> reference/paperscene/summary.md, scenes.md
PAPER_STUDIES ?= reference/paper_sphere_norolldamp $(wildcard reference/paper_df2.6_rr0.2_norolldamp)
# the long runs' steady-start summary, once `make paperbox-long` has kept it
PAPER_LONG ?= $(wildcard reference/paper_sphere_norolldamp_8D/steadystart/summary.csv)
paperscene: setup
	$(PY) -m studies.paperscene $(foreach s,$(PAPER_STUDIES),--from $(s)) $(foreach f,$(PAPER_LONG),--long $(f)) --out reference/paperscene
	$(PY) -m studies.scenes --scene "paper box (LIGGGHTS)=reference/paperscene" --scene "quick fixed layers=reference/quick-r2_figure3" \
	  --scene "quick held=reference/quick-held_figure3" --out reference/paperscene

## benchmark: the performance table (bed alone, sphere body, single contact at 0.2/0.1/0.05 d_p, raw facets, LIGGGHTS; default and tiled bed; 1-2 threads) -> results/<p>/benchmark/table.md
benchmark: config setup-liggghts
	@$(SUB) $(BED)
	$(PY) -m studies.benchmark --profile $(PROFILE) $(BENCH_ARGS)

## convergence: one knob at a time (configs/studies/convergence.yaml), sphere body, over realisations -> results/<p>/convergence/report.md; CONV_ARGS=--keep keeps it in reference/convergence_<p>/
convergence: setup config
	@$(SUB) $(BED) $(R)/shapes/sphere.stl
	$(PY) -m studies.convergence --profile $(PROFILE) --jobs $$(nproc) $(CONV_ARGS)

## mesh: the intruder's mesh edge knob (configs/studies/mesh.yaml): the sphere and the roughest shape at 0.2, 0.1 and 0.05 d_p, single contact, on the profile's bed -> results/<p>/mesh/report.md
mesh: setup config
	@$(SUB) $(BED)
	$(PY) -m studies.mesh --profile $(PROFILE) --jobs $$(nproc) $(MESH_ARGS)

## travel: the travel and window knob, read from the profile's finished runs and the kept reference runs (configs/studies/travel.yaml; no new run beyond `runs`) -> results/<p>/travel/report.md
travel: setup config
	@$(SUB) -j$(JOBS) $(RUN_METAS)
	$(PY) -m studies.travel --config $(CONFIG) --runs reference --jobs $(JOBS) $(TRAVEL_ARGS)

## paperbox: the sphere in the paper's scene, LIGGGHTS on 2 MPI ranks, hours (configs/studies/paperbox.yaml; PAPERBOX_ARGS="--study configs/studies/paperbox-yade-matched.yaml" for YADE on the same bed; PAPERBOX_ARGS=--keep stores it in reference/) -> results/paper/paperbox/<name>/report.md
paperbox: setup-liggghts
	$(PY) -m studies.paperbox $(PAPERBOX_ARGS)

## paperbox-long: the paper's box driven 8 D (the sphere at 10 m/s, LIGGGHTS on 2 ranks, about an hour) and where its drag settles (studies/steadystart.py) -> reference/paper_sphere_norolldamp_8D/
paperbox-long: setup-liggghts
	$(PY) -m studies.paperbox --study configs/studies/paperbox-long8.yaml --keep
	$(PY) -m studies.steadystart --runs reference/paper_sphere_norolldamp_8D/runs --runs reference/paper_sphere_norolldamp_long/runs \
	  --out reference/paper_sphere_norolldamp_8D/steadystart

## validate: the sphere case in YADE and LIGGGHTS on the profile's drag bed and top (fixed layers or the lid) -> results/<p>/validation/report.md (VAL_ARGS: e.g. PROFILE=held VAL_ARGS="--a-only --velocities 3 --shifts 0", the held scene in both solvers)
validate: config setup-liggghts
	@$(SUB) $(DRAG_BED) $(R)/shapes/sphere.stl
	$(PY) -m studies.validate --profile $(PROFILE) --jobs $$(nproc) $(VAL_ARGS)

## edgesweep: one still sphere swept along a flat plate and the sphere intruder's mesh, the single contact against LIGGGHTS' mesh contact step by step (seconds) -> results/<p>/edgesweep/report.md (PROFILE=ci: the cross-check's law; kept in reference/edgesweep_ci)
edgesweep: setup-venv
	$(call need,liggghts,liggghts)
	$(PY) -m studies.edgesweep --profile $(PROFILE) $(EDGESWEEP_ARGS)

## inbed: the facet intruder's contact against one YADE sphere body in the bed, over realisations -> results/<p>/inbed/report.md; INBED_ARGS="--keep reference/inbed_ci" keeps it (PROFILE=ci: what the tests read)
inbed: setup config
	@$(SUB) $(BED) $(R)/shapes/sphere.stl
	$(PY) -m studies.inbed --profile $(PROFILE) --jobs $$(nproc) $(INBED_ARGS)

## test: the test suite (installs all it runs first: yade, liggghts, slurm; uses the ci profile; lists the 25 slowest tests)
test: setup setup-liggghts setup-slurm
	$(VENV)/bin/ruff check --no-cache .
	TEST_RESULTS=$(TEST_RESULTS) $(PY) -m pytest -q --durations=25 tests

## test-fast: only the tests that need no YADE run (on a machine without YADE too)
test-fast: setup-venv
	$(VENV)/bin/ruff check --no-cache .
	TEST_RESULTS=$(TEST_RESULTS) $(PY) -m pytest -q -m "not yade and not liggghts and not slurm" tests

## clean: remove results/$(PROFILE)
clean:
	rm -rf $(R)
