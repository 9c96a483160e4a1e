# The demo pipeline, as far as the toolkit goes in this release: motion capture imported;
# the drawn paths of paths/ (SVG, CSV, JSON, VR controller log) turned into stylized
# motion by the default model; a clip restyled with the style of another. Run from the
# repository root with `make -C examples demo` after building (sh .ci/setup demo does both).
#
#   DATA  the shared mocap folder (default ../shared/data beside the repository); when it
#         is absent the demo uses synthetic clips made by the toolkit's own generator.
BIN  ?= ../build/bin
DATA ?= ../../shared/data
OUT  ?= out

XIA := $(DATA)/mocap_xia

.PHONY: demo default-model speeds ablations clean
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
	@echo "demo: wrote the imported clips, the dataset and the generated motions in $(OUT)/" >&2

# The default model committed in models/, from the official Xia training split: the
# command that made models/default.npz and models/default.log.jsonl (about 35 minutes on
# two cores). Checkpoints go to $(OUT); an interrupted run continues with RESUME=1.
TRAIN_STEPS ?= 15000
TRAIN := $(BIN)/flow-train $(OUT)/xia-dataset.npz --steps $(TRAIN_STEPS) --checkpoint-every 500
default-model: | $(OUT)
	$(BIN)/bvh-import -q --dataset $(XIA) -o $(OUT)/xia-dataset.npz
	$(TRAIN) --checkpoint $(OUT)/default.ckpt.npz $(if $(RESUME),--resume $(OUT)/default.ckpt.npz) \
	  --log models/default.log.jsonl -o models/default.npz

# The default speed dictionary of velocity-design, committed in models/: speeds, speed
# changes and turning bounds per style of walk and run, measured from the official Xia
# training split (velocity-design(1), section SPEED DICTIONARY). A few seconds.
speeds: | $(OUT)
	$(BIN)/bvh-import -q --dataset $(XIA) -o $(OUT)/xia-dataset.npz
	$(BIN)/velocity-design --build-dictionary $(OUT)/xia-dataset.npz -o models/default.speeds.json

# The paper's latent and actnorm ablations, with the default model's budget.
ablations: | $(OUT)
	$(BIN)/bvh-import -q --dataset $(XIA) -o $(OUT)/xia-dataset.npz
	$(TRAIN) --latent gaussian-mixture --checkpoint $(OUT)/gmm.ckpt.npz \
	  --log $(OUT)/gaussian-mixture.log.jsonl -o $(OUT)/gaussian-mixture.npz
	$(TRAIN) --single-actnorm --checkpoint $(OUT)/single-actnorm.ckpt.npz \
	  --log $(OUT)/single-actnorm.log.jsonl -o $(OUT)/single-actnorm.npz

$(OUT):
	mkdir -p $@

clean:
	rm -rf $(OUT)
