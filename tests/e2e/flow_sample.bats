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
  ! cmp -s a.json c.json || fail "a.json and c.json are the same bytes"
  ! cmp -s a.json d.json || fail "a.json and d.json are the same bytes"
}

# A seed is a decimal whole number that fits 64 bits: CLI11 alone would wrap -1 and clamp
# one past the top to the largest seed.
@test "the largest seed is taken as it is; a negative, a too large or a non-decimal seed is a usage error" {
  run -0 sample "$CONTROL" --seed 18446744073709551615 -o top.json
  grep -q '"seed":18446744073709551615,' top.json || fail "top.json does not record the seed as given"
  for bad in -1 18446744073709551616 99999999999999999999999 0x10 1e3 ""; do
    run --separate-stderr -2 sample "$CONTROL" --seed "$bad" -o bad.json
    assert_usage_line "--seed: '$bad' is not a whole number from 0 to 18446744073709551615"
    assert_no_output_file . bad.json
  done
}

@test "--style-strength and --content-strength weigh the labels: the style at 1.5 and runs at 2 by default, recorded; bad values are errors" {
  "$SVR_BIN/bvh-import" -q "$SYN/old_13_000.bvh" -o run.json
  run -0 sample "$CONTROL" --seed 4 -o default.json
  run -0 sample "$CONTROL" --seed 4 --style-strength 1.5 --content-strength 1,run=2 -o same.json
  run -0 sample "$CONTROL" --seed 4 --style-strength 1 -o trained.json
  run -0 sample "$CONTROL" --seed 4 --content-strength 2 -o content.json
  cmp default.json same.json
  ! cmp -s default.json trained.json || fail "default.json and trained.json are the same bytes"
  ! cmp -s default.json content.json || fail "default.json and content.json are the same bytes"
  # A run is told at 2 by default, as by name; a bare value alone tells every content.
  run -0 sample run.json --seed 4 -o run-default.json
  run -0 sample run.json --seed 4 --content-strength run=2 -o run-same.json
  run -0 sample run.json --seed 4 --content-strength 1 -o run-trained.json
  cmp run-default.json run-same.json
  ! cmp -s run-default.json run-trained.json || fail "run-default.json and run-trained.json are the same bytes"
  run -0 jq -e '.metadata["flow-sample"] | .style_strength == 1.5 and .content_strength == {"run": 2, "walk": 1}' \
    default.json
  run -0 jq -e '.metadata["flow-sample"] | .style_strength == 1 and .content_strength == {"run": 2, "walk": 1}' \
    trained.json
  run -0 jq -e '.metadata["flow-sample"].content_strength == {"run": 2, "walk": 2}' content.json
  run -0 jq -e '.metadata["flow-sample"].content_strength == {"run": 1, "walk": 1}' run-trained.json
  for bad in "--style-strength 0" "--style-strength 6" "--style-strength nan"; do
    run --separate-stderr sample "$CONTROL" $bad -o bad.json
    assert_failure 2
    assert_usage_line "${bad% *}" "above 0, at most 5"
    assert_no_output_file . bad.json
  done
  for bad in -1 nan run=6 run= =2 1,2 run=1,run=2 run:2; do
    run --separate-stderr sample "$CONTROL" --content-strength "$bad" -o bad.json
    assert_failure 2
    assert_usage_line "--content-strength: '$bad' is not C, NAME=C or both" "each C above 0 and at most 5"
    assert_no_output_file . bad.json
  done
  run --separate-stderr sample "$CONTROL" --content-strength dance=2 -o bad.json
  assert_failure 1
  assert_error_line "" "the content strength names 'dance', which the model does not have (its contents: run, walk)"
  assert_no_output_file . bad.json
}

@test "latents follow the model's latent process; --latent-correlation 0 draws each frame on its own" {
  need_numpy
  run -0 py 'm = np.load(sys.argv[1]); assert m["latent_process"].shape in [(1,), (2,)], m.files; print("ok")' "$TINY"
  # At temperature 1, the latents' own spread (at 0.7 the tiny model's own process and 0.95
  # shake alike), and the model's own poses, not low-passed.
  run -0 sample "$CONTROL" --seed 3 -t 1 --smooth 0 -o process.json
  run -0 sample "$CONTROL" --seed 3 -t 1 --smooth 0 --latent-correlation 0 -o independent.json
  run -0 sample "$CONTROL" --seed 3 -t 1 --smooth 0 --latent-correlation 0.95 -o slow.json
  run -0 jq -e '.metadata["flow-sample"].latent_correlation == "model"' process.json
  run -0 jq -e '.metadata["flow-sample"].latent_correlation == 0' independent.json
  # Frame-to-frame change of the poses relative to the hips: least with the slowest latents.
  run -0 py '
def shake(f):
    p = np.array(json.load(open(f))["positions"])
    local = p - p[:, :1]
    return np.abs(np.diff(local, axis=0)).mean()
a, b, c = (shake(f) for f in sys.argv[1:])
assert c < a < b, (c, a, b)
print("ok")' process.json independent.json slow.json
  assert_output ok
  run --separate-stderr sample "$CONTROL" --latent-correlation 1 -o out.json
  assert_failure 2
  assert_usage_line "--latent-correlation"
  assert_no_output_file . out.json
}

@test "--smooth low-passes the default model's poses: they shake less and step the same" {
  need_numpy
  "$SVR_BIN/flow-sample" -q "$CONTROL" --seed 2 -o smooth.json
  "$SVR_BIN/flow-sample" -q "$CONTROL" --seed 2 --smooth 0 -o raw.json
  run -0 jq -e '.metadata["flow-sample"].smoothing_hz == 8' smooth.json
  run -0 jq -e '.metadata["flow-sample"].smoothing_hz == 0' raw.json
  run -0 py '
s, r = (np.array(json.load(open(f))["positions"]) for f in sys.argv[1:])
jerk = lambda p: np.linalg.norm(np.diff(p, n=3, axis=0), axis=2).mean()
assert jerk(s) < 0.7 * jerk(r), (jerk(s), jerk(r))
apart = np.linalg.norm(s - r, axis=2).mean()
assert apart < 0.01, apart  # metres: the same motion, its noise gone
print("ok")' smooth.json raw.json
  assert_output ok
  run --separate-stderr sample "$CONTROL" --smooth 15 -o out.json
  assert_failure 2
  assert_usage_line "--smooth"
  assert_no_output_file . out.json
}

@test "--count writes one file a take, each its own; take 1 is the single take's motion" {
  need_numpy
  run -0 sample "$CONTROL" --seed 1 -n 3 -o 'take-%d.json'
  [[ -f take-1.json && -f take-2.json && -f take-3.json ]] || fail "missing takes: $(ls)"
  run -0 sample "$CONTROL" --seed 1 -o one.json
  run -0 jq -e '.metadata["flow-sample"].take == 1' one.json
  # Takes are generated together; batching changes only the rounding.
  run -0 py '
take = [np.array(json.load(open(f))["positions"]) for f in sys.argv[1:]]
assert np.abs(take[0] - take[3]).max() < 1e-3, np.abs(take[0] - take[3]).max()
assert np.abs(take[0] - take[1]).mean() > 1e-3 and np.abs(take[1] - take[2]).mean() > 1e-3
print("ok")' take-1.json take-2.json take-3.json one.json
  assert_output ok
}

# At temperature 0 the takes of one control draw the same latents: in step they are one
# motion, out of step each starts its clock at its own phase.
@test "--out-of-step: takes of one control step apart, recorded in the metadata; by default they step together" {
  need_numpy
  run -0 sample "$CONTROL" --seed 1 -n 2 -t 0 -o 'together-%d.json'
  run -0 sample "$CONTROL" --seed 1 -n 2 -t 0 --out-of-step -o 'apart-%d.json'
  run -0 jq -e '.metadata["flow-sample"].out_of_step == true' apart-2.json
  run -0 jq -e '.metadata["flow-sample"].out_of_step == false' together-2.json
  run -0 py '
t1, t2, a1, a2 = [np.array(json.load(open(f))["positions"]) for f in sys.argv[1:]]
assert np.abs(t1 - t2).max() < 1e-5, np.abs(t1 - t2).max()
assert np.abs(a1 - a2).max() > 1e-3, np.abs(a1 - a2).max()
print("ok")' together-1.json together-2.json apart-1.json apart-2.json
  assert_output ok
}

@test "--stream writes one JSON line a frame, the same poses as the whole motion" {
  need_numpy
  run -0 sample "$CONTROL" --seed 6 -o whole.json
  "$SVR_BIN/flow-sample" -m "$TINY" "$CONTROL" --seed 6 --stream >lines.jsonl
  run -0 py '
whole = json.load(open(sys.argv[1]))
lines = [json.loads(line) for line in open(sys.argv[2])]
assert len(lines) == len(whole["positions"]), (len(lines), len(whole["positions"]))
assert [l["metadata"]["flow-sample"]["frame"] for l in lines] == list(range(len(lines)))
streamed = np.array([l["positions"][0] for l in lines])
assert np.abs(streamed - np.array(whole["positions"])).max() < 1e-5
print("ok")' whole.json lines.jsonl
  assert_output ok
  run --separate-stderr sample "$CONTROL" --stream -o file.json
  assert_failure 2
  assert_usage_line "--stream" "standard output"
}

@test "--stream with --count: frame by frame, each frame's takes in order, the takes' own poses" {
  need_numpy
  run -0 sample "$CONTROL" --seed 6 -n 2 -o take-%d.json
  "$SVR_BIN/flow-sample" -m "$TINY" "$CONTROL" --seed 6 -n 2 --stream >lines.jsonl
  run -0 py '
lines = [json.loads(line) for line in open(sys.argv[1])]
takes = [np.array(json.load(open(f))["positions"]) for f in sys.argv[2:]]
order = [(l["metadata"]["flow-sample"]["frame"], l["metadata"]["flow-sample"]["take"]) for l in lines]
assert order == [(t, k) for t in range(len(takes[0])) for k in (1, 2)], order[-14:]
for k, take in enumerate(takes):
    streamed = np.array([l["positions"][0] for l in lines if l["metadata"]["flow-sample"]["take"] == k + 1])
    assert np.abs(streamed - take).max() < 1e-5
print("ok")' lines.jsonl take-1.json take-2.json
  assert_output ok
}

@test "--style overrides the control's labels; an unknown style lists the model's" {
  run -0 sample "$CONTROL" --style proud -o proud.json
  run -0 jq -e '.labels.style.names[.labels.style.index[0]] == "proud"' proud.json
  run --separate-stderr sample "$CONTROL" --style happy -o bad.json
  assert_failure 1
  assert_error_line "" "unknown style 'happy'" "neutral, old, proud"
  assert_no_output_file . bad.json
}

@test "STYLEVR_MODEL chooses the model as --model does; a missing one is an error" {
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
