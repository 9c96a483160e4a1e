#!/usr/bin/env bats
# flow-transfer end to end: synthetic clips through the tiny model fixture (and Xia clips
# through the default model), the style clip's latents looped, and bad input.

load helpers

TINY=$E2E_DIR/../fixtures/model/tiny.npz

setup_file() {
  setup_synthetic_file
  export CONTENT=$BATS_FILE_TMPDIR/neutral.json STYLE=$BATS_FILE_TMPDIR/proud.json
  "$SVR_BIN/bvh-import" -q "$SYN/neutral_01_000.bvh" -o "$CONTENT"
  "$SVR_BIN/bvh-import" -q "$SYN/proud_01_001.bvh" -o "$STYLE"
}

setup() {
  TOOL=flow-transfer
  make_work_dir
}

transfer() { "$SVR_BIN/flow-transfer" -m "$TINY" "$@"; }

@test "the content clip comes out in the style clip's style, with its own length and root path" {
  need_numpy
  run -0 transfer "$CONTENT" -s "$STYLE" -o out.npz
  run -0 py '
c, m = json.load(open(sys.argv[1])), np.load(sys.argv[2])
assert m["positions"].shape == (len(c["positions"]), 21, 3), m["positions"].shape
assert np.isfinite(m["positions"]).all()
assert np.allclose(m["root"], c["root"], atol=1e-5)
assert {m["style_names"][i] for i in m["style"]} == {"proud"}
assert {m["content_names"][i] for i in m["content"]} == {c["labels"]["content"]["names"][0]}
assert json.loads(str(m["metadata"]))["source"] == "neutral_01_000.bvh"
print("ok")' "$CONTENT" out.npz
  assert_output ok
}

@test "a style clip shorter than the content clip has its latents repeated" {
  need_numpy
  py '
c = json.load(open(sys.argv[1]))
for key in ("positions", "root", "displacements"): c[key] = c[key][:12]
for key in ("style", "content"): c["labels"][key]["index"] = c["labels"][key]["index"][:12]
c["contacts"]["flags"] = c["contacts"]["flags"][:12]
json.dump(c, open("short.json", "w"))' "$STYLE"
  run -0 transfer "$CONTENT" -s short.json -o out.json
  run -0 jq -e --slurpfile c "$CONTENT" '(.positions | length) == ($c[0].positions | length)' out.json
}

@test "the same inputs give the same bytes" {
  run -0 transfer "$CONTENT" -s "$STYLE" -o a.json
  run -0 transfer -s "$STYLE" -o b.json <"$CONTENT"
  cmp a.json b.json
}

@test "bad input: one error line, exit 1 or 2, no output file" {
  run --separate-stderr transfer "$CONTENT" -o out.json
  assert_failure 2
  assert_usage_line "--style-clip"
  "$SVR_BIN/bvh-import" -q "$SYN/proud_01_001.bvh" -o pose.npy
  run --separate-stderr transfer "$CONTENT" -s pose.npy -o out.json
  assert_failure 1
  assert_error_line "pose.npy" "no fps"
  "$SVR_BIN/bvh-import" -q "$SYN/proud_01_001.bvh" --fps 24 -o slow.json
  run --separate-stderr transfer "$CONTENT" -s slow.json -o out.json
  assert_failure 1
  assert_error_line "" "style clip" "30 fps"
  "$SVR_BIN/bvh-import" -q "$SYN/proud_01_001.bvh" --style angry -o angry.json
  run --separate-stderr transfer "$CONTENT" -s angry.json -o out.json
  assert_failure 1
  assert_error_line "" "unknown style 'angry'" "neutral, old, proud"
  run --separate-stderr transfer "$CONTENT" -s /nonexistent.json -o out.json
  assert_failure 1
  assert_error_line "/nonexistent.json"
  assert_no_output_file . out.json
}

@test "real data: a Xia test clip restyled by the default model keeps its trajectory and length" {
  need_xia
  need_numpy
  "$SVR_BIN/bvh-import" -q "$XIA/neutral_01_000.bvh" -o neutral.json
  "$SVR_BIN/bvh-import" -q "$XIA/old_13_000.bvh" -o old.json
  run -0 "$SVR_BIN/flow-transfer" -q neutral.json -s old.json -o restyled.npz
  run -0 py '
c, m = json.load(open(sys.argv[1])), np.load(sys.argv[2])
assert m["positions"].shape == np.asarray(c["positions"]).shape
assert np.allclose(m["root"], c["root"], atol=1e-5)
assert {m["style_names"][i] for i in m["style"]} == {"old"}
assert {m["content_names"][i] for i in m["content"]} == {"walk"}
gap = np.abs(m["positions"][:, 0, [0, 2]] - np.asarray(c["root"])[:, :2]).max()
assert gap < 0.3, gap
print("ok")' neutral.json restyled.npz
  assert_output ok
}

@test "real data: a Xia test clip restyled with itself by the default model comes back as it was" {
  need_xia
  need_numpy
  "$SVR_BIN/bvh-import" -q "$XIA/proud_01_000.bvh" -o proud.json
  run -0 "$SVR_BIN/flow-transfer" -q proud.json -s proud.json --smooth 0 -o same.npz
  run -0 "$SVR_BIN/flow-transfer" -q proud.json -s proud.json -o smooth.npz
  run -0 py '
c, m = json.load(open(sys.argv[1])), np.load(sys.argv[2])
error = np.abs(m["positions"] - np.asarray(c["positions"])).max()
assert error < 1e-3, error
# Low-passed (the default), within a centimetre.
error = np.abs(np.load(sys.argv[3])["positions"] - np.asarray(c["positions"])).max()
assert error < 1e-2, error
print("ok")' proud.json same.npz smooth.npz
  assert_output ok
}
