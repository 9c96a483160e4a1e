#!/usr/bin/env bats
# flow-sample end to end: controls from imported clips, the tiny model fixture (and the
# default model on real data), reproducibility, several takes, the model lookup, and bad
# input.

load helpers

TINY=$E2E_DIR/../fixtures/model/tiny.npz

setup_file() {
  setup_synthetic_file
  export CONTROL=$BATS_FILE_TMPDIR/control.json
  "$SVR_BIN/bvh-import" -q "$SYN/old_01_000.bvh" -o "$CONTROL"
}

setup() {
  TOOL=flow-sample
  make_work_dir
}

sample() { "$SVR_BIN/flow-sample" -m "$TINY" "$@"; }

@test "a control stream becomes a motion of the same length along the same root path" {
  need_numpy
  run -0 sample "$CONTROL" --seed 2 -o motion.npz
  run -0 py '
c, m = json.load(open(sys.argv[1])), np.load(sys.argv[2])
frames = len(c["displacements"])
assert m["positions"].shape == (frames, 21, 3), m["positions"].shape
assert np.isfinite(m["positions"]).all()
assert np.allclose(m["root"], c["root"], atol=1e-5), "root path changed"
assert list(m["style_names"]) == ["neutral", "old", "proud"] and set(m["style"]) == {1}
meta = json.loads(str(m["metadata"]))
assert meta["flow-sample"]["seed"] == 2 and meta["flow-sample"]["take"] == 1, meta
hips = m["positions"][:, 0, [0, 2]]
root = np.asarray(c["root"])[:, :2]
assert np.abs(hips - root).max() < 0.5, "the hips left the root path"
print("ok")' "$CONTROL" motion.npz
  assert_output ok
}

@test "the same seed gives the same bytes; another seed or temperature another motion" {
  run -0 sample "$CONTROL" --seed 4 -o a.json
  run -0 sample "$CONTROL" --seed 4 -o b.json
  run -0 sample "$CONTROL" --seed 5 -o c.json
  run -0 sample "$CONTROL" --seed 4 -t 0.2 -o d.json
  cmp a.json b.json
  ! cmp -s a.json c.json
  ! cmp -s a.json d.json
}

@test "--count writes one file a take, each its own, and take k does not depend on the count" {
  run -0 sample "$CONTROL" --seed 1 -n 3 -o 'take-%d.json'
  [[ -f take-1.json && -f take-2.json && -f take-3.json ]] || fail "missing takes: $(ls)"
  ! cmp -s take-1.json take-2.json
  run -0 sample "$CONTROL" --seed 1 -o one.json
  run -0 jq -e '.metadata["flow-sample"].take == 1' one.json
  # The take number is in the metadata; the motion of take 1 is the same.
  run -0 jq -c '.positions' one.json
  single=$output
  run -0 jq -c '.positions' take-1.json
  [[ $output == "$single" ]] || fail "take 1 of three differs from a single take"
}

@test "--style overrides the control's labels; an unknown style lists the model's" {
  run -0 sample "$CONTROL" --style proud -o proud.json
  run -0 jq -e '.labels.style.names[.labels.style.index[0]] == "proud"' proud.json
  run --separate-stderr sample "$CONTROL" --style happy -o bad.json
  assert_failure 1
  assert_error_line "" "unknown style 'happy'" "neutral, old, proud"
  assert_no_output_file . bad.json
}

@test "the model comes from --model, else STYLEVR_MODEL, else the default model" {
  run -0 env STYLEVR_MODEL="$TINY" "$SVR_BIN/flow-sample" "$CONTROL" --seed 3 -o env.json
  run -0 sample "$CONTROL" --seed 3 -o flag.json
  cmp env.json flag.json
  run --separate-stderr env STYLEVR_MODEL=/nonexistent/model.npz "$SVR_BIN/flow-sample" "$CONTROL" -o x.json
  assert_failure 1
  assert_error_line "/nonexistent/model.npz" "cannot"
  assert_no_output_file . x.json
}

@test "bad input: one error line, exit 1, no output file" {
  "$SVR_BIN/bvh-import" -q "$SYN/old_01_000.bvh" --fps 60 -o fast.json
  run --separate-stderr sample fast.json -o out.json
  assert_failure 1
  assert_error_line "" "60" "30 fps"
  "$SVR_BIN/bvh-import" -q "$SYN/old_01_000.bvh" -o pose.npy
  run --separate-stderr sample pose.npy -o out.json
  assert_failure 1
  assert_error_line "pose.npy" "no fps"
  run --separate-stderr sample -o out.json <<<'{"format": "stylevr-motion", "version": 1, "fps": 30}'
  assert_failure 1
  assert_error_line "stdin" "no displacements"
  head -c 300 "$TINY" >broken.npz
  run --separate-stderr "$SVR_BIN/flow-sample" -m broken.npz "$CONTROL" -o out.json
  assert_failure 1
  assert_error_line "broken.npz"
  run --separate-stderr sample "$CONTROL" -n 2 -o out.json
  assert_failure 2
  assert_usage_line "--count 2" "%d"
  assert_no_output_file . out.json
}
