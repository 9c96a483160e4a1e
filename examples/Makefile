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

.PHONY: demo clean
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

$(OUT):
	mkdir -p $@

clean:
	rm -rf $(OUT)
