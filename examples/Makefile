# The demo pipeline, as far as the toolkit goes in this release: real motion capture in,
# motion streams and a training dataset out. Run from the repository root with
# `make -C examples demo` after building (sh .ci/setup demo does both).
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
	@echo "demo: wrote $(OUT)/proud_walk.json, $(OUT)/old_run.npz and $(OUT)/xia-dataset.npz" >&2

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
