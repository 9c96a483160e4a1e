#!/usr/bin/env bats
# The generation pipeline end to end with the default model:
#   traj-draw-import PATH | velocity-design --style S --gait walk | flow-sample
# from each example path of examples/paths/ and for every style of the model; and the
# physical quality of generated motion against real Xia test clips.

load helpers

PATHS=$E2E_DIR/../../examples/paths

setup() {
  TOOL=flow-sample
  make_work_dir
}

# Generates along $1 in style $2; checks the motion follows the designed root path.
generate_along() {
  "$SVR_BIN/traj-draw-import" -q "$1" | "$SVR_BIN/velocity-design" -q --style "$2" --gait walk >control.json ||
    fail "no control for $1 in style $2"
  "$SVR_BIN/flow-sample" -q control.json --seed 1 -o motion.npz || fail "flow-sample failed on $1 in style $2"
  py '
c, m = json.load(open(sys.argv[1])), np.load(sys.argv[2])
frames = len(c["root"])
assert m["positions"].shape == (frames, 21, 3) and np.isfinite(m["positions"]).all(), m["positions"].shape
assert {m["style_names"][i] for i in m["style"]} == {sys.argv[3]}
gap = np.abs(m["positions"][:, 0, [0, 2]] - np.asarray(c["root"])[:, :2]).max()
assert gap < 0.3, "the hips are %.2f m from the path" % gap
assert m["positions"][:, :, 1].min() > -0.1, "below the floor"' control.json motion.npz "$2" ||
    fail "bad motion along $1 in style $2"
}

@test "every example path, drawn in every format, becomes a motion that follows it" {
  need_numpy
  for path in "$PATHS"/figure-eight.svg "$PATHS"/walk.csv "$PATHS"/square.json "$PATHS"/controller.vrlog; do
    generate_along "$path" proud
  done
}

@test "every style of the default model generates along a drawn path" {
  need_numpy
  run -0 py 'print(" ".join(np.load(sys.argv[1])["style_names"]))' "$E2E_DIR/../../examples/models/default.npz"
  for style in $output; do
    generate_along "$PATHS/figure-eight.svg" "$style"
  done
}

@test "real data: generated walks keep bone lengths within 6% and jitter within 2.5 times the data's" {
  need_xia
  need_jq
  for style in angry childlike depressed neutral old proud sexy strutting; do
    "$SVR_BIN/bvh-import" -q "$XIA/${style}_01_000.bvh" -o "real_$style.json"
    "$SVR_BIN/flow-sample" -q "real_$style.json" -t 0 -o "generated_$style.json"
    "$SVR_BIN/motion-eval" -q --no-classifiers "generated_$style.json" --reference "real_$style.json" \
      --json "eval_$style.json"
  done
  # Means over the clips: bones against the real clip's, jitter over the real clip's.
  run -0 jq -s -c '{bones: (map(.motions[0].bone_deviation_percent) | add / length),
                    jitter_ratio: (map(.motions[0].jitter_ratio) | add / length)}' eval_*.json
  echo "$output" >&3
  run -0 jq -e '.bones < 6 and .jitter_ratio < 2.5' <<<"$output"
}
