#!/usr/bin/env bats
# motion-eval end to end: measures of imported and generated clips, classifiers trained on
# the synthetic data set, the benchmark of the tiny model fixture (and, on real data, of the
# default model with the default classifiers), and bad input.

load helpers

TINY=$E2E_DIR/../fixtures/model/tiny.npz

setup_file() {
  setup_synthetic_file
  export DATASET=$BATS_FILE_TMPDIR/dataset.npz CLASSIFIERS=$BATS_FILE_TMPDIR/classifiers.npz
  export CLIP=$BATS_FILE_TMPDIR/old.json OTHER=$BATS_FILE_TMPDIR/proud.json
  # Two test clips of each style, so that the silhouette and real pairs of one style exist.
  "$SVR_BIN/bvh-import" -q --dataset "$SYN" --test-fraction 0.3 -o "$DATASET"
  "$SVR_BIN/motion-eval" -q --train-classifiers --dataset "$DATASET" --classifier-steps 300 -o "$CLASSIFIERS"
  "$SVR_BIN/bvh-import" -q "$SYN/old_01_000.bvh" -o "$CLIP"
  "$SVR_BIN/bvh-import" -q "$SYN/proud_13_001.bvh" -o "$OTHER"
}

setup() {
  TOOL=motion-eval
  make_work_dir
}

evaluate() { "$SVR_BIN/motion-eval" --classifiers "$CLASSIFIERS" "$@"; }

@test "real clips: rigid bones, their labels recognised, the JSON on stdout and the table on stderr" {
  need_jq
  run --separate-stderr evaluate "$CLIP" "$OTHER"
  assert_success
  echo "$output" >report.json
  run -0 jq -e '.format == "stylevr-eval" and .version == 1 and .kind == "motions"
    and (.motions | length) == 2 and .bone_reference == "median"
    and ([.motions[].bone_deviation_percent] | max) < 0.01
    and ([.motions[].recognition.style | .intended == .recognised] | all)
    and ([.motions[].recognition.content | .intended == .recognised] | all)
    and .all.style_recognition.rate == 1 and .all.frames == (.motions | map(.frames) | add)
    and ([.motions[] | .foot_sliding_cm_s, .jitter_m_s3, .planted_share] | all(. >= 0))' report.json
  [[ $stderr == *"sliding"*"bones"*"jitter"* ]] || fail "no table on stderr: $stderr"
  [[ $stderr == *"style old"*"(right)"* ]] || fail "the table does not say the recognised style: $stderr"
  [[ $(grep '^all ' <<<"$stderr") == *"style 2 of 2 right content 2 of 2 right" ]] ||
    fail "the all row does not count the recognised labels: $stderr"
}

@test "--table prints the table on stdout, --json writes the report to a file, -q silences stderr" {
  need_jq
  run --separate-stderr evaluate "$CLIP" --table --json report.json
  assert_success
  assert_no_stderr
  [[ $output == *"motion"*"frames"*"sliding"* ]] || fail "no table on stdout: $output"
  run -0 jq -e '.motions[0].name == env.CLIP' report.json
  run --separate-stderr evaluate -q - <"$CLIP"
  assert_success
  assert_no_stderr
  run -0 jq -e '.motions[0].name == "stdin"' <<<"$output"
}

@test "takes of one control: diversity between them, the real clip as the reference" {
  need_jq
  "$SVR_BIN/flow-sample" -q -m "$TINY" "$CLIP" -n 3 --seed 4 -o take-%d.json
  run -0 evaluate -q take-1.json take-2.json take-3.json --same-control --reference "$CLIP"
  echo "$output" >report.json
  run -0 jq -e '.all.diversity_cm > 0 and .all.shifted_diversity_cm > 0
    and .all.shifted_diversity_cm <= .all.diversity_cm and .bone_reference == "reference"
    and .reference.jitter_ratio == 1 and (.motions | length) == 3
    and ([.motions[].jitter_ratio] | all(. > 0))' report.json
  # Identical takes do not differ.
  run -0 evaluate -q take-1.json take-1.json --same-control
  run -0 jq -e '.all.diversity_cm == 0 and .all.shifted_diversity_cm == 0' <<<"$output"
}

@test "--no-classifiers leaves recognition out; \$STYLEVR_CLASSIFIERS names the file" {
  need_jq
  run --separate-stderr "$SVR_BIN/motion-eval" "$CLIP" --no-classifiers
  assert_success
  run -0 jq -e '.motions[0] | has("recognition") | not' <<<"$output"
  run -0 env STYLEVR_CLASSIFIERS="$CLASSIFIERS" "$SVR_BIN/motion-eval" -q "$CLIP"
  run -0 jq -e '.motions[0].recognition.style.recognised == "old"' <<<"$output"
}

@test "--train-classifiers: the same data and seed give the same bytes, with the accuracies recorded" {
  need_numpy
  run -0 "$SVR_BIN/motion-eval" -q --train-classifiers --dataset "$DATASET" --classifier-steps 300 -o again.npz
  cmp "$CLASSIFIERS" again.npz
  run -0 py '
c = np.load(sys.argv[1])
assert str(c["format"]) == "stylevr-classifiers" and int(c["version"]) == 1
assert list(c["targets"]) == ["style", "content"]
assert list(c["style/labels"]) == ["neutral", "old", "proud"]
assert c["style/hidden_weight"].shape == (258, 64)
training = json.loads(str(c["style/training"]))
assert training["test_accuracy"] == 1.0, training
print("ok")' again.npz
  assert_output ok
}

@test "--classifier-features pose: classifiers without the root's rates, so flagged in the file; speed alone does not change their verdict" {
  need_numpy
  run -0 "$SVR_BIN/motion-eval" -q --train-classifiers --dataset "$DATASET" --classifier-steps 300 \
    --classifier-features pose -o pose.npz
  run -0 py '
c = np.load(sys.argv[1])
for target in ("style", "content"):
    assert int(c[target + "/root_rates"]) == 0, target
    assert json.loads(str(c[target + "/training"]))["options"]["root_rates"] is False
print("ok")' pose.npz
  assert_output ok
  # The same body carried along x at 2.4 m/s more: the same recognition and scores, where
  # the classifiers of all the features take the old walk for a run.
  py '
m = json.load(open(sys.argv[1]))
for t, frame in enumerate(m["positions"]):
    for joint in frame: joint[0] += 0.08 * t
for t, root in enumerate(m["root"]): root[0] += 0.08 * t
del m["displacements"]
json.dump(m, open("fast.json", "w"))' "$CLIP"
  for classifiers in pose.npz "$CLASSIFIERS"; do
    for file in "$CLIP" fast.json; do
      "$SVR_BIN/motion-eval" -q --classifiers "$classifiers" "$file" | jq -c '.motions[0].recognition'
    done >"verdicts.$(basename "$classifiers")"
  done
  [[ $(sort -u verdicts.pose.npz | wc -l) -eq 1 ]] || fail "the faster root changed the verdict: $(cat verdicts.pose.npz)"
  [[ $(sort -u "verdicts.$(basename "$CLASSIFIERS")" | wc -l) -eq 2 ]] ||
    fail "the classifiers of all the features did not see the speed: $(cat "verdicts.$(basename "$CLASSIFIERS")")"
  run --separate-stderr "$SVR_BIN/motion-eval" "$CLIP" --classifier-features pose
  assert_failure 2
  assert_usage_line "--classifier-features requires --train-classifiers"
  run --separate-stderr "$SVR_BIN/motion-eval" --train-classifiers --dataset "$DATASET" --classifier-features body -o x.npz
  assert_failure 2
  assert_usage_line "--classifier-features: body not in {all,pose}"
  assert_no_output_file . x.npz
}

@test "--benchmark: the tiny model on the synthetic test clips, every measure, the same bytes twice" {
  need_jq
  run --separate-stderr evaluate --benchmark --dataset "$DATASET" -m "$TINY" -n 2 --long-frames 60 --json a.json
  assert_success
  [[ $stderr == *"Table I"*"SCoeff"*"SC, transfer"*"continuity"*"NLL"* ]] || fail "no table on stderr: $stderr"
  [[ -z $output ]] || fail "stdout is not empty with --json: $output"
  run -0 jq -e '.kind == "benchmark" and .test.clips > 1
    and (.table.scoeff.model | type) == "number" and (.table.scoeff.reference | type) == "number"
    and .table.sc_cm.mean > 0 and .table.sc_cm.count > 0 and .table.sc_cm.self.count == .test.clips
    and .table.continuity.test > 0
    and .table.continuity.long > 0 and (.table.nll.test | type) == "number"
    and ([.lines[].name] == ["real", "generated", "transferred", "long", "long-footfixed"])
    and .lines[0].style_recognition.rate == 1 and .lines[0].jitter_ratio == 1
    and .lines[1].motions == 2 * .test.clips and .lines[1].diversity_cm > 0
    and .lines[0].shifted_diversity_cm <= .lines[0].diversity_cm
    and .lines[1].shifted_diversity_cm <= .lines[1].diversity_cm
    and (.lines[1].style_recognition.confusion | length) == 3
    and (.style_codes.clips | length) == .test.clips and .options.takes == 2
    and (.speeds | endswith("default.speeds.json"))
    and .lines[3].motions > 0 and .lines[3].frames == 60 * .lines[3].motions' a.json
  run -0 evaluate -q --benchmark --dataset "$DATASET" -m "$TINY" -n 2 --long-frames 60 --json b.json
  cmp a.json b.json
  # A test clip left out.
  first=$(jq -r '.style_codes.clips[0].name' a.json)
  run -0 evaluate -q --benchmark --dataset "$DATASET" -m "$TINY" -n 1 --long-frames 60 --leave-out "$first" --json c.json
  run -0 jq -e --slurpfile a a.json --arg first "$first" '.test.clips == $a[0].test.clips - 1
    and ([.style_codes.clips[].name] | index($first) == null) and .options.leave_out == [$first]' c.json
  run --separate-stderr evaluate -q --benchmark --dataset "$DATASET" -m "$TINY" --leave-out nothing.bvh --json c.json
  assert_failure 1
  assert_error_line "" "'nothing.bvh' is not a test clip"
  # The label strengths: recorded, generation's own; transfer decodes at 1 whatever they are.
  run -0 evaluate -q --benchmark --dataset "$DATASET" -m "$TINY" -n 2 --long-frames 60 --style-strength 1 \
    --content-strength 2 --json d.json
  run -0 jq -e --slurpfile a a.json '.options.style_strength == 1 and .options.content_strength == {"run": 2, "walk": 2}
    and $a[0].options.style_strength == 1.5 and $a[0].options.content_strength == {"run": 2, "walk": 1}
    and .lines[1] != $a[0].lines[1] and .lines[3] != $a[0].lines[3] and .lines[2] == $a[0].lines[2]
    and .table.sc_cm == $a[0].table.sc_cm' d.json
}

@test "bad input: one error line, exit 1 or 2, no output file" {
  run --separate-stderr evaluate --benchmark -m "$TINY" --json out.json
  assert_failure 2
  assert_usage_line "--benchmark needs --dataset"
  run --separate-stderr evaluate "$CLIP" -o out.json
  assert_failure 2
  assert_usage_line "--json FILE"
  run --separate-stderr evaluate --train-classifiers --dataset "$DATASET"
  assert_failure 2
  assert_usage_line "needs -o FILE"
  run --separate-stderr evaluate --benchmark --dataset "$DATASET" "$CLIP"
  assert_failure 2
  run --separate-stderr evaluate "$CLIP" --same-control
  assert_failure 2
  assert_usage_line "two or more"
  run --separate-stderr evaluate "$CLIP" --speeds x.json
  assert_failure 2
  assert_usage_line "--speeds is for --benchmark"
  # A dictionary without the synthetic test clips' styles cannot time their paths.
  jq '.entries |= map(select(.style == "angry"))' "$E2E_DIR/../../examples/models/default.speeds.json" >angry.speeds.json
  run --separate-stderr evaluate -q --benchmark --dataset "$DATASET" -m "$TINY" --speeds angry.speeds.json --json out.json
  assert_failure 1
  assert_error_line "" "no walk or run test clip has its style in the speed dictionary"
  assert_no_output_file . out.json
  run --separate-stderr evaluate "$CLIP" --same-control
  assert_failure 2
  assert_usage_line "two or more"
  "$SVR_BIN/bvh-import" -q "$SYN/old_01_000.bvh" -o pose.npy
  run --separate-stderr evaluate pose.npy --json out.json
  assert_failure 1
  assert_error_line "pose.npy" "no fps"
  "$SVR_BIN/bvh-import" -q "$SYN/old_01_000.bvh" --fps 20 -o slow.json
  run --separate-stderr evaluate "$CLIP" slow.json --same-control --json out.json
  assert_failure 1
  assert_error_line "slow.json" "same frame count"
  run --separate-stderr "$SVR_BIN/motion-eval" "$CLIP" --classifiers /nonexistent.npz --json out.json
  assert_failure 1
  assert_error_line "/nonexistent.npz"
  head -c 300 "$CLASSIFIERS" >broken.npz
  run --separate-stderr "$SVR_BIN/motion-eval" "$CLIP" --classifiers broken.npz --json out.json
  assert_failure 1
  assert_error_line "broken.npz"
  run --separate-stderr "$SVR_BIN/motion-eval" "$CLIP" --classifiers "$TINY" --json out.json
  assert_failure 1
  assert_error_line "$TINY" "not a classifier file"
  "$SVR_BIN/bvh-import" -q "$SYN/old_01_000.bvh" --style angry -o angry.json
  run --separate-stderr evaluate angry.json --json out.json
  assert_failure 1
  assert_error_line "angry.json" "does not know style 'angry'"
  # The default model knows the Xia labels, not the synthetic data set's.
  run --separate-stderr evaluate --benchmark --dataset "$DATASET" --json out.json
  assert_failure 1
  assert_error_line "" "the dataset's labels are not the model's"
  assert_no_output_file . out.json
  run --separate-stderr evaluate --train-classifiers --dataset "$TINY" -o out.npz
  assert_failure 1
  assert_error_line "$TINY"
  assert_no_output_file . out.npz
  # A report or classifier file that could not be written is said before the work.
  run --separate-stderr evaluate --benchmark --dataset "$DATASET" -m "$TINY" --json missing/out.json
  assert_failure 1
  assert_error_line "missing/out.json" "cannot create output"
  run --separate-stderr evaluate --train-classifiers --dataset "$DATASET" -o missing/out.npz
  assert_failure 1
  assert_error_line "missing/out.npz" "cannot create output"
}

@test "real data: the default classifiers recognise Xia test clips; the benchmark of the default model runs" {
  need_xia
  need_jq
  "$SVR_BIN/bvh-import" -q --dataset "$XIA" -o xia.npz
  "$SVR_BIN/bvh-import" -q "$XIA/old_13_000.bvh" -o old.json
  run -0 "$SVR_BIN/motion-eval" -q old.json
  run -0 jq -e '.motions[0].recognition | .style.recognised == "old" and .content.recognised == "run"' <<<"$output"
  run -0 "$SVR_BIN/motion-eval" -q --benchmark --dataset xia.npz -n 1 --long-frames 64 --json xia.json
  run -0 jq -e '.test.clips == 56 and .table.sc_cm.count > 500 and (.table.nll.test | type) == "number"
    and .lines[0].style_recognition.total == 56' xia.json
  # Each test clip restyled with itself comes back: the transfer itself loses nothing, the
  # low-pass filter on its poses a third of a millimetre.
  run -0 jq -e '.table.sc_cm.self.count == 56 and .table.sc_cm.self.mean < 0.1' xia.json
}
