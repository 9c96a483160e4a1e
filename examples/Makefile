# The demo pipeline: motion capture imported; the drawn paths of paths/ (SVG, CSV, JSON,
# VR controller log) turned into stylized motion by the default model; a clip restyled with
# the style of another; each generated and restyled motion (OUT/NAME.json or .npz) then put
# on the built-in avatar with its feet fixed, as an animated character in OUT/NAME.glb. Run
# from the repository root with `make -C examples demo` after building (sh .ci/setup demo
# does both).
#
#   DATA  the shared mocap folder (default ../shared/data beside the repository); when it
#         is absent the demo uses synthetic clips made by the toolkit's own generator.
BIN  ?= ../build/bin
DATA ?= ../../shared/data
OUT  ?= out

XIA := $(DATA)/mocap_xia

# The demo's generated and restyled motions, each made a GLB file of the same name.
DEMO_MOTIONS := proud_figure_eight.json old_walk_run-1.npz old_walk_run-2.npz depressed_square.json \
  angry_controller.json proud_walk_as_old.json

.PHONY: demo default-model stitched-model remeasure speeds ablations ablations-more drawn-paths classifiers paper-table clean
demo: | $(OUT)
ifneq ($(wildcard $(XIA)/proud_01_000.bvh),)
	$(BIN)/bvh-import $(XIA)/proud_01_000.bvh -o $(OUT)/proud_walk.json
	$(BIN)/bvh-import $(XIA)/old_13_000.bvh -o $(OUT)/old_run.npz
	$(BIN)/bvh-import --dataset $(XIA) -o $(OUT)/xia-dataset.npz
else
	@echo "demo: $(XIA) not found; using synthetic clips instead" >&2
	$(BIN)/synthetic-bvh $(OUT)/synthetic >/dev/null
	$(BIN)/bvh-import $(OUT)/synthetic/proud_01_000.bvh -o $(OUT)/proud_walk.json
	$(BIN)/bvh-import $(OUT)/synthetic/old_13_000.bvh -o $(OUT)/old_run.npz
	$(BIN)/bvh-import --dataset $(OUT)/synthetic -o $(OUT)/xia-dataset.npz
endif
	$(BIN)/traj-draw-import paths/figure-eight.svg | $(BIN)/velocity-design --style proud --gait walk \
	  | $(BIN)/flow-sample --seed 3 -o $(OUT)/proud_figure_eight.json
	$(BIN)/traj-draw-import paths/walk.csv | $(BIN)/velocity-design --plan 'walk@old:4m,run@old' \
	  | $(BIN)/flow-sample --seed 1 -n 2 -o $(OUT)/old_walk_run-%d.npz
	$(BIN)/traj-draw-import paths/square.json | $(BIN)/velocity-design --style depressed --gait walk \
	  | $(BIN)/flow-sample --seed 2 -o $(OUT)/depressed_square.json
	$(BIN)/traj-draw-import paths/controller.vrlog | $(BIN)/velocity-design --style angry --gait run \
	  | $(BIN)/flow-sample --seed 4 -o $(OUT)/angry_controller.json
	$(BIN)/flow-transfer $(OUT)/proud_walk.json --style-clip $(OUT)/old_run.npz -o $(OUT)/proud_walk_as_old.json
	for motion in $(DEMO_MOTIONS); do \
	  $(BIN)/retarget -q $(OUT)/$$motion | $(BIN)/footfix -q | $(BIN)/export-gltf -q -o $(OUT)/$${motion%.*}.glb \
	    || exit 1; \
	done
	@echo "demo: wrote the imported clips, the dataset, the generated and restyled motions and their GLB files in $(OUT)/" >&2

# The default model committed in models/, from the official Xia training split: the
# command that made models/default.npz and models/default.log.jsonl (30 minutes alone on
# two cores). Checkpoints go to $(OUT); an interrupted run continues with RESUME=1.
# REST_START, the share of windows rolled out from a standstill (flow-train(1),
# --rest-start); REST_START=0 BONE_LENGTH=0 trains the recipe of the earlier default model
# (models/README.md, "Why the model is trained from standstills"). BONE_LENGTH, the weight of the
# bone length loss (--bone-length-weight); BONE_LENGTH=0 trains the recipe of the default
# model before it had one (models/README.md, "Why a bone length loss").
TRAIN_STEPS ?= 12000
REST_START ?= 0.3
BONE_LENGTH ?= 20
TRAIN := $(BIN)/flow-train $(OUT)/xia-dataset.npz --steps $(TRAIN_STEPS) --rest-start $(REST_START) \
  --bone-length-weight $(BONE_LENGTH) --checkpoint-every 500
default-model: | $(OUT)
	$(BIN)/bvh-import -q --dataset $(XIA) -o $(OUT)/xia-dataset.npz
	$(TRAIN) --checkpoint $(OUT)/default.ckpt.npz $(if $(RESUME),--resume $(OUT)/default.ckpt.npz) \
	  --log models/default.log.jsonl -o models/default.npz

# A model on longer training clips: the earlier default recipe (without --rest-start) on
# windows of 64 frames, 16 a step (as many modelled frames a step), with each style's
# training walks and runs also stitched into longer clips (bvh-import(1), --stitch).
# Measured against the earlier default model in models/README.md ("Longer training clips"); not
# committed. 26 minutes alone on two cores.
# STITCHED_OPTIONS, more options of flow-train (models/README.md tries --continuity-weight 600).
STITCHED_OPTIONS ?=
stitched-model: | $(OUT)
	$(BIN)/bvh-import -q --dataset $(XIA) --stitch run,walk --window 64 -o $(OUT)/xia-dataset-stitched.npz
	$(BIN)/flow-train $(OUT)/xia-dataset-stitched.npz --window 64 --batch-size 16 --steps $(TRAIN_STEPS) \
	  $(STITCHED_OPTIONS) \
	  --checkpoint-every 500 --checkpoint $(OUT)/stitched.ckpt.npz $(if $(RESUME),--resume $(OUT)/stitched.ckpt.npz) \
	  --log $(OUT)/stitched.log.jsonl -o $(OUT)/stitched.npz

# The default model's gait cadence and latent process, measured again on the official Xia
# training split by this release's flow-train (--remeasure), without training: training
# does not depend on them, so this is the model `make default-model` would write now.
remeasure: | $(OUT)
	$(BIN)/bvh-import -q --dataset $(XIA) -o $(OUT)/xia-dataset.npz
	$(BIN)/flow-train -q $(OUT)/xia-dataset.npz --remeasure models/default.npz -o models/default.npz

# The default speed dictionary of velocity-design, committed in models/: speeds, speed
# changes and turning bounds per style of walk and run, measured from the official Xia
# training split (velocity-design(1), section SPEED DICTIONARY). A few seconds.
speeds: | $(OUT)
	$(BIN)/bvh-import -q --dataset $(XIA) -o $(OUT)/xia-dataset.npz
	$(BIN)/velocity-design --build-dictionary $(OUT)/xia-dataset.npz -o models/default.speeds.json

# The paper's latent and actnorm ablations, with the default model's budget. An ablation
# that diverges stops with exit status 1 (flow-train(1), --divergence-margin): its log is
# kept for the paper table, and the next one still runs ("-").
ablations: | $(OUT)
	$(BIN)/bvh-import -q --dataset $(XIA) -o $(OUT)/xia-dataset.npz
	-$(TRAIN) --latent gaussian-mixture --checkpoint $(OUT)/gmm.ckpt.npz \
	  --log $(OUT)/gaussian-mixture.log.jsonl -o $(OUT)/gaussian-mixture.npz
	-$(TRAIN) --single-actnorm --checkpoint $(OUT)/single-actnorm.ckpt.npz \
	  --log $(OUT)/single-actnorm.log.jsonl -o $(OUT)/single-actnorm.npz

# The other two ablations of the issue: the single-Gaussian latent (MoGlow-like) and global
# attention, with the same budget.
ablations-more: | $(OUT)
	$(BIN)/bvh-import -q --dataset $(XIA) -o $(OUT)/xia-dataset.npz
	-$(TRAIN) --latent gaussian --checkpoint $(OUT)/gaussian.ckpt.npz \
	  --log $(OUT)/gaussian.log.jsonl -o $(OUT)/gaussian.npz
	-$(TRAIN) --global-attention --checkpoint $(OUT)/global-attention.ckpt.npz \
	  --log $(OUT)/global-attention.log.jsonl -o $(OUT)/global-attention.npz

# The evaluation (motion-eval(1)). EVAL_CLIPS is the folder of BVH clips whose dataset file
# the classifiers train on and the benchmark tests on (its test split: for the Xia data the
# official one); EVAL_IMPORT, more options of bvh-import --dataset.
EVAL_CLIPS ?= $(XIA)
EVAL_IMPORT ?=
EVAL_DATASET := $(OUT)/eval-dataset.npz
CLASSIFIERS ?= models/default.classifiers.npz
$(EVAL_DATASET): | $(OUT)
	@test -d $(EVAL_CLIPS) || { echo "$(EVAL_CLIPS) not found: give EVAL_CLIPS=FOLDER of BVH clips" >&2; exit 1; }
	$(BIN)/bvh-import -q --dataset $(EVAL_CLIPS) $(EVAL_IMPORT) -o $@

# Generation along the drawn paths of paths/ by the model FLOWSMM (below), in each style of
# DRAWN_STYLES (the default model's), walked and run, with seeds 1 and 2, into OUT/drawn/;
# then motion-eval's reports of the walks and of the runs, with recognition by CLASSIFIERS:
# OUT/drawn-walks.json and OUT/drawn-runs.json (the README's figures along drawn paths).
# Under a minute.
DRAWN := paths/figure-eight.svg paths/walk.csv paths/square.json paths/controller.vrlog
DRAWN_STYLES ?= angry childlike depressed neutral old proud sexy strutting
drawn-paths: | $(OUT)
	mkdir -p $(OUT)/drawn
	for path in $(DRAWN); do for style in $(DRAWN_STYLES); do for gait in walk run; do for seed in 1 2; do \
	  $(BIN)/traj-draw-import -q $$path | $(BIN)/velocity-design -q --style $$style --gait $$gait \
	    | $(BIN)/flow-sample -q -m $(FLOWSMM) --seed $$seed \
	      -o $(OUT)/drawn/$$(basename $$path)-$$style-$$gait-$$seed.npz || exit 1; \
	done; done; done; done
	$(foreach g,walk run,$(BIN)/motion-eval -q -m $(FLOWSMM) --classifiers $(CLASSIFIERS) \
	  --json $(OUT)/drawn-$(g)s.json $(OUT)/drawn/*-$(g)-*.npz &&) true

# The style and content classifiers committed in models/, trained on the training clips
# (seconds). Their accuracies on the test clips are in the file and printed.
classifiers: $(EVAL_DATASET)
	$(BIN)/motion-eval --train-classifiers --dataset $(EVAL_DATASET) -o $(CLASSIFIERS)

# The paper's Table I and figures: FlowSMM (FLOWSMM, the default model) and each ablation
# found in ABLATIONS (the files `make ablations` and `make ablations-more` write), measured
# on the test split with the real clips as the reference, into PAPER/: table.md (with the
# machine and the date), one JSON report a model, and the PNG plots (gnuplot): train and
# test NLL from the training logs (MODEL.log.jsonl beside each model), the style codes'
# principal components, the style classifier's confusion on generated motion.
FLOWSMM ?= models/default.npz
ABLATIONS ?= $(OUT)
PAPER ?= paper
PYTHON ?= python3
GNUPLOT ?= gnuplot
# Test clips that are near copies of training clips (../shared/data/mocap_xia/SOURCE.md):
# FlowSMM is measured without them as well. Empty: not.
LEAVE_OUT ?= old_16_000.bvh,strutting_01_000.bvh
# Generation as the paper's: the labels at the strength every model was trained with, 1
# (flow-sample's default tells the style at 1.5 and runs at 2; models/README.md measures both).
PAPER_GENERATION ?= --style-strength 1 --content-strength 1
ABLATION_NAMES := gaussian-mixture single-actnorm gaussian global-attention
FOUND := $(foreach a,$(ABLATION_NAMES),$(if $(wildcard $(ABLATIONS)/$(a).npz),$(a)))
paper-table: $(EVAL_DATASET)
	mkdir -p $(PAPER)
	@date +%s >$(OUT)/paper-table.start
	$(BIN)/motion-eval -q --benchmark --dataset $(EVAL_DATASET) -m $(FLOWSMM) --classifiers $(CLASSIFIERS) \
	  $(PAPER_GENERATION) --json $(PAPER)/flowsmm.json
	$(if $(LEAVE_OUT),$(BIN)/motion-eval -q --benchmark --dataset $(EVAL_DATASET) -m $(FLOWSMM) \
	  --classifiers $(CLASSIFIERS) $(PAPER_GENERATION) --leave-out $(LEAVE_OUT) \
	  --json $(PAPER)/flowsmm-left-out.json)
	$(foreach a,$(FOUND),$(BIN)/motion-eval -q --benchmark --dataset $(EVAL_DATASET) -m $(ABLATIONS)/$(a).npz \
	  --classifiers $(CLASSIFIERS) $(PAPER_GENERATION) --json $(PAPER)/$(a).json &&) true
	$(PYTHON) paper_table.py --out $(PAPER) --started $$(cat $(OUT)/paper-table.start) \
	  --classifiers $(CLASSIFIERS) --dataset-source $(EVAL_CLIPS) --not-found "$(foreach a,$(filter-out $(FOUND),$(ABLATION_NAMES)),$(a)$(if $(wildcard $(ABLATIONS)/$(a).log.jsonl),:$(ABLATIONS)/$(a).log.jsonl))" \
	  FlowSMM=$(PAPER)/flowsmm.json:$(FLOWSMM:.npz=.log.jsonl) \
	  $(if $(LEAVE_OUT),FlowSMM-left-out=$(PAPER)/flowsmm-left-out.json) \
	  $(foreach a,$(FOUND),$(a)=$(PAPER)/$(a).json:$(ABLATIONS)/$(a).log.jsonl)
	$(GNUPLOT) -e "out='$(PAPER)/nll.png'; data='$(PAPER)/nll.dat'" plots/nll.gp
	$(GNUPLOT) -e "out='$(PAPER)/style-codes.png'; data='$(PAPER)/style-codes.dat'" plots/style_codes.gp
	$(GNUPLOT) -e "out='$(PAPER)/confusion.png'; data='$(PAPER)/confusion.dat'; tics='$(PAPER)/confusion.tics'" plots/confusion.gp
	@echo "paper-table: wrote $(PAPER)/table.md and its plots" >&2

$(OUT):
	mkdir -p $@

clean:
	rm -rf $(OUT)
