#!/usr/bin/env bats
# velocity-design end to end: path streams (made here, as traj-draw-import writes them:
# root rows, no fps) -> control streams that flow-sample accepts; plans by distance, by
# time and from a JSON file; the speed dictionary, built and found; and bad input.

load helpers

TINY=$E2E_DIR/../fixtures/model/tiny.npz

# Writes a path stream to $1: a straight line of $2 m along +z, a point every $3 m (0.1),
# then, when $4 is given, a left turn of 90 degrees at one point and $4 m along +x.
make_path() {
  "$PY" - "$@" <<'EOF'
import json, math, sys
out, first = sys.argv[1], float(sys.argv[2])
step = float(sys.argv[3]) if len(sys.argv) > 3 else 0.1
second = float(sys.argv[4]) if len(sys.argv) > 4 else 0.0
n = round(first / step)
root = [[0.0, first * i / n, 0.0] for i in range(n + 1)]
if second > 0:
    root[-1][2] = math.pi / 2
    m = round(second / step)
    root += [[second * i / m, first, math.pi / 2] for i in range(1, m + 1)]
json.dump({"format": "stylevr-motion", "version": 1, "root": root,
           "metadata": {"source": "drawn.svg"}}, open(out, "w"))
EOF
}

setup_file() {
  export STRAIGHT=$BATS_FILE_TMPDIR/straight.json CORNER=$BATS_FILE_TMPDIR/corner.json
  make_path "$STRAIGHT" 10
  make_path "$CORNER" 5 0.05 5
}

setup() {
  TOOL=velocity-design
  make_work_dir
}

vd() { "$SVR_BIN/velocity-design" "$@"; }

# Content (or style, $3) label of every frame of control stream $1, one a line.
labels() { jq -r --arg kind "${2:-content}" '.labels[$kind] as $l | $l.index[] | $l.names[.]' "$1"; }

@test "a path stream becomes a control stream that flow-sample generates along" {
  need_numpy
  run -0 vd "$STRAIGHT" --style proud --gait walk -o control.json
  run -0 py '
c = json.load(open(sys.argv[1]))
root, d = np.array(c["root"]), np.array(c["displacements"])
assert c["fps"] == 30 and len(root) == len(d) > 300, (c["fps"], len(root))
assert np.allclose(d[0], 0) and np.allclose(root[0], [0, 0, 0]), (d[0], root[0])
assert abs(root[-1][1] - 10) < 1e-4, root[-1]
speed = np.hypot(d[:, 0], d[:, 1]) * 30
meta = c["metadata"]["velocity-design"]
e = [x for x in json.load(open(sys.argv[2]))["entries"] if x["style"] == "proud" and x["content"] == "walk"][0]
assert abs(speed.max() - e["speed"]) < 1e-4, (speed.max(), e["speed"])
assert np.abs(np.diff(speed)).max() <= e["acceleration"] / 30 + 1e-4, "speed jumps"
assert speed[1] < 0.05 and speed[-1] < 0.05, "not from rest to rest"
assert c["metadata"]["source"] == "drawn.svg" and meta["plan"] == "walk:rest" and meta["style"] == "proud", meta
assert c["labels"]["style"]["names"] == ["proud"] and c["labels"]["content"]["names"] == ["walk"]
print("ok")' control.json "$E2E_DIR/../../examples/models/default.speeds.json"
  assert_output ok
  run -0 "$SVR_BIN/flow-sample" -m "$TINY" control.json --seed 3 -o motion.json
  run -0 jq -e '(.positions | length) == (input.root | length)' motion.json control.json
  # The same in a pipe.
  vd -q --style old --gait run <"$STRAIGHT" | "$SVR_BIN/flow-sample" -m "$TINY" -o piped.json
  run -0 jq -e '.labels.content as $l | [$l.index[] | $l.names[.]] | unique == ["run"]' piped.json
}

@test "a plan by distance switches states where it says" {
  need_numpy
  run -0 vd "$STRAIGHT" --plan 'walk:3m,run@old:4m,walk@proud:rest' -o control.json
  run -0 py '
c = json.load(open(sys.argv[1]))
d = np.array(c["displacements"])
s = np.concatenate([[0], np.cumsum(np.hypot(d[1:, 0], d[1:, 1]))])
content = [c["labels"]["content"]["names"][i] for i in c["labels"]["content"]["index"]]
style = [c["labels"]["style"]["names"][i] for i in c["labels"]["style"]["index"]]
for t in range(len(s)):
    if 3.05 < s[t] < 6.95:
        want = ("run", "old")
    else:
        want = ("walk", "neutral" if s[t] < 2.95 else "proud" if s[t] > 7.05 else None)
    if want[1] and (content[t], style[t]) != want:
        sys.exit("frame %d at %.2f m: %s %s, expected %s" % (t, s[t], content[t], style[t], want))
segments = c["metadata"]["velocity-design"]["segments"]
assert [(x["state"], x["style"], x["start"], x["end"]) for x in segments] == \
    [("walk", "neutral", 0, 3), ("run", "old", 3, 7), ("walk", "proud", 7, 10)], segments
print("ok")' control.json
  assert_output ok
  run -0 "$SVR_BIN/flow-sample" -m "$TINY" control.json -o motion.json
}

@test "a plan by time lasts its durations; idle stands still" {
  run -0 vd "$STRAIGHT" --plan 'idle:1s,walk:2s,run:rest,idle:0.5s' -o control.json
  run -0 jq -c '[.metadata["velocity-design"].segments[] | [.state, .start_time, .end_time]] | .[0:2]' control.json
  assert_output '[["idle",0,1],["walk",1,3]]'
  run -0 labels control.json
  # Frames 0 to 30 stand (content walk), frames 31 to 89 walk, then the run.
  [[ $(sed -n '1p;31p;90p' <<<"$output" | paste -sd,) == walk,walk,walk ]] || fail "labels: $(uniq -c <<<"$output")"
  [[ $(sed -n '92p' <<<"$output") == run ]] || fail "no run after 3 s: $(uniq -c <<<"$output")"
  run -0 jq -e '[.displacements[0:31][] | map(. == 0) | all] | all' control.json
  run -0 jq -e '[.displacements[-15:][] | map(. == 0) | all] | all' control.json
}

@test "a JSON plan file gives the same control as its string form" {
  cat >plan.json <<'EOF'
{"segments": [{"state": "walk", "style": "old", "distance": 4}, {"state": "run", "duration": 2},
              {"state": "walk"}]}
EOF
  run -0 vd "$STRAIGHT" --plan @plan.json -o from-file.json
  run -0 vd "$STRAIGHT" --plan 'walk@old:4m,run:2s,walk' -o from-string.json
  run -0 jq -c 'del(.metadata)' from-file.json
  file=$output
  run -0 jq -c 'del(.metadata)' from-string.json
  [[ $output == "$file" ]] || fail "the JSON plan and the string plan differ"
}

@test "a sharp corner slows down to the turning bound and turns at the path's heading" {
  need_numpy
  run -0 vd "$CORNER" --style neutral -o control.json
  run -0 py '
c = json.load(open(sys.argv[1]))
e = [x for x in json.load(open(sys.argv[2]))["entries"] if x["style"] == "neutral" and x["content"] == "walk"][0]
d, root = np.array(c["displacements"]), np.array(c["root"])
speed, turning = np.hypot(d[:, 0], d[:, 1]) * 30, np.abs(d[:, 2]) * 30
assert turning.max() <= e["turning_rate"] + 1e-3, (turning.max(), e["turning_rate"])
assert speed[turning > 1e-6].max() < 0.1 * e["speed"], "no slow-down at the corner"
assert abs(speed.max() - e["speed"]) < 1e-4
assert abs(root[-1, 2] - np.pi / 2) < 1e-5 and abs(root[-1, 0] - 5) < 1e-4, root[-1]
print("ok")' control.json "$E2E_DIR/../../examples/models/default.speeds.json"
  assert_output ok
}

@test "a log line gives each moving segment's length, duration and average speed beside its speed, a run's pace" {
  need_jq
  run --separate-stderr vd "$CORNER" --style neutral --plan walk:3m,run -o control.json
  echo "$stderr" >&3
  [[ $stderr == *"'walk:3m' (neutral): 3.0 m in "*"'run:rest' (neutral): 7.0 m in "* ]] || fail "segments: $stderr"
  # The figures are the control's own (its metadata), rounded to 0.01.
  jq -r '.metadata["velocity-design"].segments[] | def r: . * 100 | round / 100 | tostring;
    (.end - .start) as $m | (.end_time - .start_time) as $s |
    "m in " + ($s | r) + " s, " + ($m / $s | r) + " m/s on average, its speed " + (.speed | r) + " m/s"' \
    control.json >expected.txt
  [[ $(wc -l <expected.txt) -eq 2 ]] || fail "not two segments: $(cat expected.txt)"
  while read -r line; do
    [[ $stderr == *"$line"* ]] || fail "no '$line' in the log: $stderr"
  done <expected.txt
  # The run's line says how much of it goes at a run's pace: its frames at least halfway from
  # the neutral walk's typical speed to the run's. The walk's says nothing of it.
  need_numpy
  share=$(py '
c, e = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))["entries"]
speed = {x["content"]: x["speed"] for x in e if x["style"] == "neutral"}
run = c["metadata"]["velocity-design"]["segments"][1]
d = np.array(c["displacements"])
t, v = np.arange(len(d)) / 30, np.hypot(d[:, 0], d[:, 1]) * 30
inside = (t >= run["start_time"]) & (t < run["end_time"])
print(int(100 * (v[inside] >= (speed["walk"] + speed["run"]) / 2).mean() + 0.5))' control.json \
    "$E2E_DIR/../../examples/models/default.speeds.json")
  [[ $stderr == *"'run:rest' (neutral): "*" m/s, at a run's pace $share% of its time"* ]] ||
    fail "no run's pace of $share%: $stderr"
  [[ $(grep "'walk:3m'" <<<"$stderr") != *pace* ]] || fail "the walk's line speaks of a run's pace: $stderr"
}

@test "--build-dictionary measures the Xia training split as the committed default" {
  need_xia
  "$SVR_BIN/bvh-import" -q --dataset "$XIA" -o xia-dataset.npz
  run --separate-stderr vd --build-dictionary xia-dataset.npz -o speeds.json
  assert_success
  [[ $stderr == *"measured 16 (style, content) pairs"* ]] || fail "no summary: $stderr"
  run -0 jq -r '.format, .version, .source, (.entries | length)' speeds.json
  assert_output $'stylevr-speeds\n1\nxia-dataset.npz\n16'
  run -0 jq -e '[.entries[] | select(.content == "walk") | .speed > 0.5 and .speed < 2] | all' speeds.json
  run -0 jq -e 'input as $d | [.entries, $d.entries] | (.[0] | map(.speed)) == (.[1] | map(.speed))' \
    speeds.json "$E2E_DIR/../../examples/models/default.speeds.json"
}

@test "--build-dictionary borrows the bounds a straight clip cannot measure, and says so" {
  need_bandai
  "$SVR_BIN/bvh-import" -q --dataset "$BANDAI" -o bandai.npz
  run --separate-stderr vd --build-dictionary bandai.npz -o speeds.json
  assert_success
  [[ $stderr == *"(normal, run) lateral_acceleration, turning_rate: the other styles' median"* ]] ||
    fail "no borrowed bounds in the log: $stderr"
  # Only the normal run (24 frames, straight) borrows; its turning rate is the median of the other runs'.
  run -0 jq -c '[.entries[] | select(.borrowed) | [.style, .content, .borrowed]]' speeds.json
  assert_output '[["normal","run",["lateral_acceleration","turning_rate"]]]'
  run -0 jq -e '[.entries[] | select(.content == "run" and .style != "normal") | .turning_rate] | sort
    | (if length % 2 == 1 then .[length / 2 | floor] else (.[length / 2 - 1] + .[length / 2]) / 2 end) as $m
    | input | .entries[] | select(.style == "normal" and .content == "run") | .turning_rate == $m' \
    speeds.json speeds.json
  # The dictionary times a path with the borrowed bounds.
  run -0 vd --speeds speeds.json --style normal --gait run "$STRAIGHT" -o control.json
}

@test "--build-dictionary refuses clips that never change speed, and writes nothing" {
  setup_synthetic_file
  "$SVR_BIN/bvh-import" -q --dataset "$SYN" -o dataset.npz
  run --separate-stderr vd --build-dictionary dataset.npz -o speeds.json
  assert_failure 1
  assert_error_line "dataset.npz: entries[0].acceleration" "expected 0.01 or more" "never change speed"
  assert_no_output_file . speeds.json
}

@test "the dictionary comes from --speeds, else STYLEVR_SPEEDS, else the default" {
  jq '(.entries[] | select(.style == "neutral" and .content == "walk")) |= (.speed = 0.6 | .speed_min = 0.5)' \
    "$E2E_DIR/../../examples/models/default.speeds.json" >slow.json
  run -0 vd --speeds slow.json "$STRAIGHT" -o a.json
  run -0 env STYLEVR_SPEEDS="$PWD/slow.json" "$SVR_BIN/velocity-design" "$STRAIGHT" -o b.json
  run -0 jq -c 'del(.metadata)' a.json
  flag=$output
  run -0 jq -c 'del(.metadata)' b.json
  [[ $output == "$flag" ]] || fail "--speeds and STYLEVR_SPEEDS differ"
  run -0 jq -e --arg p "$PWD/slow.json" \
    '.metadata["velocity-design"] | .speeds == $p and .segments[0].speed == 0.6' b.json
  run -0 vd "$STRAIGHT" -o default.json
  run -0 jq -r '.metadata["velocity-design"].speeds' default.json
  [[ $output == */default.speeds.json ]] || fail "not the default dictionary: $output"
  run -0 jq -e '(.root | length) < (input.root | length)' default.json a.json
}

@test "--speed-variation draws seeded speeds within the measured spread" {
  run -0 vd "$STRAIGHT" --plan 'walk:5m,walk' --speed-variation 1 --seed 7 -o a.json
  run -0 vd "$STRAIGHT" --plan 'walk:5m,walk' --speed-variation 1 --seed 7 -o b.json
  run -0 vd "$STRAIGHT" --plan 'walk:5m,walk' --speed-variation 1 --seed 8 -o c.json
  cmp a.json b.json
  ! cmp -s a.json c.json || fail "a.json and c.json are the same bytes"
  run -0 jq -e '.metadata["velocity-design"] | .seed == 7 and .speed_variation == 1 and
                (.segments[0].speed != .segments[1].speed)' a.json
}

@test "bad input: one error line, exit 1, no output file" {
  run --separate-stderr vd -o out.json <<<'{"format": "stylevr-motion", "version": 1}'
  assert_failure 1
  assert_error_line "stdin" "no root"
  run --separate-stderr vd -o out.json <<<'{"format": "stylevr-motion", "version": 1, "root": [[0, 0, 0]]}'
  assert_failure 1
  assert_error_line "stdin: root" "1 point" "at least 2"
  run --separate-stderr vd -o out.json <<<'{"version": 1, "root": [[1, 2, 0], [1, 2, 0.5]]}'
  assert_failure 1
  assert_error_line "stdin: root" "no length"
  jq '.fps = 30' "$STRAIGHT" >timed.json
  run --separate-stderr vd timed.json -o out.json
  assert_failure 1
  assert_error_line "timed.json" "fps 30" "already timed"
  jq '.displacements = [.root[] | [0, 0, 0]]' "$STRAIGHT" >extra.json
  run --separate-stderr vd extra.json -o out.json
  assert_failure 1
  assert_error_line "extra.json: displacements" "only"
  run --separate-stderr vd "$STRAIGHT" --style happy -o out.json
  assert_failure 1
  assert_error_line "" "unknown style 'happy'" "angry, childlike, depressed, neutral, old, proud, sexy, strutting"
  run --separate-stderr vd "$STRAIGHT" --plan 'walk:4m,run:6m,walk:2m' -o out.json
  assert_failure 1
  assert_error_line "$STRAIGHT" "the plan covers 12.00 m" "the path is 10.00 m long"
  run --separate-stderr vd "$STRAIGHT" --plan 'run:60s,walk' -o out.json
  assert_failure 1
  assert_error_line "$STRAIGHT" "plan segment 1 (run for 60.00 s) does not fit the path"
  echo '{"segments": [{"state": "walk", "distance": "far"}]}' >bad-plan.json
  run --separate-stderr vd "$STRAIGHT" --plan @bad-plan.json -o out.json
  assert_failure 1
  assert_error_line "bad-plan.json: segments[0].distance" "positive number"
  echo '{"format": "stylevr-speeds", "version": 1, "entries": []}' >empty.json
  run --separate-stderr vd "$STRAIGHT" --speeds empty.json -o out.json
  assert_failure 1
  assert_error_line "empty.json: entries" "no entries"
  run --separate-stderr vd "$STRAIGHT" --speeds /nonexistent/speeds.json -o out.json
  assert_failure 1
  assert_error_line "/nonexistent/speeds.json" "cannot"
  run --separate-stderr vd --build-dictionary "$TINY" -o out.json
  assert_failure 1
  assert_error_line "$TINY"
  run --separate-stderr vd "$STRAIGHT" --format npy -o out.npy
  assert_failure 1
  assert_error_line "" "NPY output needs positions"
  assert_no_output_file . out.npy
  assert_no_output_file . out.json
}

@test "a non-finite path value is refused" {
  need_numpy
  py 'np.savez(sys.argv[1], format=np.array("stylevr-motion"), version=np.int32(1),
             root=np.array([[0, 0, 0], [0, np.nan, 0], [0, 2, 0]], dtype=np.float32))' nan.npz
  run --separate-stderr vd nan.npz -o out.json
  assert_failure 1
  assert_error_line "" "non-finite" "root"
  assert_no_output_file . out.json
}

@test "usage errors: a plan that does not parse, contradicting options; exit 2, no output file" {
  run --separate-stderr vd "$STRAIGHT" --plan 'walk:4x,run' -o out.json
  assert_failure 2
  assert_usage_line "bad plan 'walk:4x,run'" "'walk:4x' has the amount '4x'" "STATE[@STYLE][:AMOUNT]" "e.g. 'walk:4m"
  run --separate-stderr vd "$STRAIGHT" --plan 'jog:4m' -o out.json
  assert_failure 2
  assert_usage_line "unknown state 'jog'" "STATE idle, walk or run"
  run --separate-stderr vd "$STRAIGHT" --plan 'idle:2m,walk' -o out.json
  assert_failure 2
  assert_usage_line "idle stands still for a duration"
  run --separate-stderr vd "$STRAIGHT" --plan 'walk' --gait run -o out.json
  assert_failure 2
  run --separate-stderr vd --build-dictionary x.npz --plan walk -o out.json
  assert_failure 2
  run --separate-stderr vd "$STRAIGHT" --gait idle -o out.json
  assert_failure 2
  run --separate-stderr vd "$STRAIGHT" --speed-scale 0 -o out.json
  assert_failure 2
  assert_no_output_file . out.json
}
