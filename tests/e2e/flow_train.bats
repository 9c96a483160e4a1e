#!/usr/bin/env bats
# flow-train end to end: a short training run on the synthetic data set, resuming, the
# model file it writes, and bad input.

load helpers

setup_file() {
  setup_synthetic_file
  export DATASET=$BATS_FILE_TMPDIR/synthetic.npz
  "$SVR_BIN/bvh-import" -q --dataset "$SYN" --window 16 -o "$DATASET"
}

setup() {
  TOOL=flow-train
  make_work_dir
}

train() { "$SVR_BIN/flow-train" --preset tiny --window 16 --batch-size 4 "$@"; }

@test "a short run writes a model file that numpy reads, and reports progress" {
  need_numpy
  run --separate-stderr train "$DATASET" --steps 6 --evaluate-every 3 --log log.jsonl -o model.npz
  assert_success
  [[ $stderr == *"step 0 (initialised)  test nll "* ]] || fail "no step 0 line: $stderr"
  [[ $stderr == *"step 6/6 "*"frames/s"* ]] || fail "no progress of step 6: $stderr"
  run -0 py '
d = np.load(sys.argv[1])
config = json.loads(str(d["config"]))
assert str(d["format"]) == "stylevr-model", d["format"]
assert config["num_steps"] == 2 and config["preset"] == "tiny", config
assert list(d["style_names"]) == ["neutral", "old", "proud"], d["style_names"]
assert d["param/steps.0.linear.lower"].shape == (63, 63)
training = json.loads(str(d["training"]))
assert training["steps"] == 6 and np.isfinite(training["final_test_nll"]), training
print("ok")' model.npz
  assert_output ok
  run -0 jq -s 'map(.step) == [0, 1, 3, 6]' log.jsonl
  assert_output true
}

@test "the same seed gives the same model, byte for byte; another seed another" {
  run -0 train "$DATASET" --steps 3 -q --seed 5 -o a.npz
  run -0 train "$DATASET" --steps 3 -q --seed 5 -o b.npz
  run -0 train "$DATASET" --steps 3 -q --seed 6 -o c.npz
  cmp a.npz b.npz
  ! cmp -s a.npz c.npz || fail "a.npz and c.npz are the same bytes"
}

# OPTION KEY: trained with OPTION 0.5 the model is another than without it, the same bytes
# for the same seed, and its training record holds KEY = 0.5 (and none without it).
trains_and_records() {
  need_numpy
  run -0 train "$DATASET" --steps 3 -q -o plain.npz
  run -0 train "$DATASET" --steps 3 -q "$1" 0.5 -o a.npz
  run -0 train "$DATASET" --steps 3 -q "$1" 0.5 -o b.npz
  cmp a.npz b.npz
  ! cmp -s a.npz plain.npz || fail "$1 0.5 trained the model trained without it"
  run -0 py '
plain, used = (json.loads(str(np.load(f)["training"])) for f in sys.argv[1:3])
assert sys.argv[3] not in plain and used[sys.argv[3]] == 0.5, (plain, used)
print("ok")' plain.npz a.npz "$2"
  assert_output ok
}

@test "--style-dropout trains another model, the same for the same seed, and records it" {
  trains_and_records --style-dropout style_dropout
}

@test "--rest-start trains another model, the same for the same seed, and records it" {
  trains_and_records --rest-start rest_start
}

@test "resuming from a checkpoint gives the model of the run that was not interrupted" {
  run -0 train "$DATASET" --steps 4 -q -o straight.npz
  run -0 train "$DATASET" --steps 4 --stop-after 2 -q --checkpoint run.ckpt -o half.npz
  run --separate-stderr train "$DATASET" --steps 4 --resume run.ckpt -o resumed.npz
  assert_success
  [[ $stderr == *"resuming at step 2"* ]] || fail "no resume line: $stderr"
  cmp straight.npz resumed.npz
  ! cmp -s straight.npz half.npz || fail "straight.npz and half.npz are the same bytes"
}

@test "a model file is not a dataset: exit 1, one line" {
  run -0 train "$DATASET" --steps 1 -q -o model.npz
  run --separate-stderr train model.npz --steps 1 -o out.npz
  assert_failure 1
  assert_error_line "model.npz" "not a dataset file"
  assert_no_output_file . out.npz
}

@test "a truncated dataset, a motion stream and a missing file: exit 1, one line, no output" {
  head -c 5000 "$DATASET" > cut.npz
  run --separate-stderr train cut.npz --steps 1 -o out.npz
  assert_failure 1
  assert_error_line "cut.npz"
  assert_no_output_file . out.npz
  "$SVR_BIN/bvh-import" "$SYN/old_01_000.bvh" -o motion.npz
  run --separate-stderr train motion.npz --steps 1 -o out.npz
  assert_failure 1
  assert_error_line "motion.npz" "not a dataset file"
  run --separate-stderr train nowhere.npz --steps 1 -o out.npz
  assert_failure 1
  assert_error_line "nowhere.npz" "cannot open"
  assert_no_output_file . out.npz
}

# A model or checkpoint that could not be written is said before any training, not after it.
@test "-o or --checkpoint in a folder that is missing (or read-only): exit 1 before the first step" {
  run --separate-stderr train "$DATASET" --steps 1 --log log.jsonl -o missing/out.npz
  assert_failure 1
  assert_error_line "missing/out.npz" "cannot create output"
  [[ ! -e log.jsonl ]] || fail "training started: $(cat log.jsonl)"
  run --separate-stderr train "$DATASET" --steps 1 --checkpoint missing/ckpt.npz -o out.npz
  assert_failure 1
  assert_error_line "missing/ckpt.npz" "cannot create output"
  assert_no_output_file . out.npz
  mkdir locked && chmod a-w locked
  if [[ ! -w locked ]]; then  # root writes anywhere
    run --separate-stderr train "$DATASET" --steps 1 -o locked/out.npz
    assert_failure 1
    assert_error_line "locked/out.npz" "cannot create output"
  fi
  [[ -z $(ls -A locked) ]] || fail "a file was left in locked/: $(ls -A locked)"
}

@test "resuming from a model file that is no checkpoint: exit 1" {
  run -0 train "$DATASET" --steps 1 -q -o model.npz
  run --separate-stderr train "$DATASET" --steps 2 --resume model.npz -o out.npz
  assert_failure 1
  assert_error_line "model.npz" "not a checkpoint"
  assert_no_output_file . out.npz
}

@test "--remeasure writes the model a run of this release would: the same bytes" {
  run -0 train "$DATASET" --steps 2 -q -o model.npz
  run --separate-stderr "$SVR_BIN/flow-train" "$DATASET" --remeasure model.npz -o again.npz
  assert_success
  [[ $stderr == *"measured the gait cadence and the latent process of model.npz"* ]] || fail "no log line: $stderr"
  cmp model.npz again.npz
}

@test "--remeasure puts back a cadence that is off, and keeps the flow" {
  need_numpy
  run -0 train "$DATASET" --steps 2 -q -o model.npz
  run -0 py '
d = dict(np.load(sys.argv[1]))
assert (d["gait_rate"] > 0).any(), d["gait_rate"]
d["gait_rate"] = d["gait_rate"] * 2
np.savez(sys.argv[2], **d)' model.npz off.npz
  run -0 "$SVR_BIN/flow-train" -q "$DATASET" --remeasure off.npz -o again.npz
  run -0 py '
a, b = np.load(sys.argv[1]), np.load(sys.argv[2])
assert sorted(a.files) == sorted(b.files)
for k in a.files:
    assert np.array_equal(a[k], b[k]), k
print("ok")' model.npz again.npz
  assert_output ok
}

@test "--remeasure refuses a checkpoint, a dataset of other labels, and --resume" {
  run -0 train "$DATASET" --steps 2 -q --checkpoint run.ckpt -o model.npz
  run --separate-stderr "$SVR_BIN/flow-train" "$DATASET" --remeasure run.ckpt -o out.npz
  assert_failure 1
  assert_error_line "run.ckpt" "is a checkpoint"
  assert_no_output_file . out.npz
  run -0 "$SVR_BIN/bvh-import" -q --dataset "$SYN" --window 16 --style other -o other.npz
  run --separate-stderr "$SVR_BIN/flow-train" other.npz --remeasure model.npz -o out.npz
  assert_failure 1
  assert_error_line "model.npz" "other labels"
  assert_no_output_file . out.npz
  run --separate-stderr "$SVR_BIN/flow-train" "$DATASET" --remeasure model.npz --resume run.ckpt -o out.npz
  assert_failure 2
}

@test "--init fine-tunes a model: its flow and normalisation to start from, recorded, resumable" {
  need_numpy
  run -0 train "$DATASET" --steps 3 -q -o first.npz
  # Other data of the same labels, whose own statistics differ: the synthetic walks stitched.
  run -0 "$SVR_BIN/bvh-import" -q --dataset "$SYN" --window 16 --stitch walk -o more.npz
  tune() { "$SVR_BIN/flow-train" more.npz --window 16 --batch-size 4 --init first.npz --learning-rate 1e-4 "$@"; }
  run --separate-stderr tune --steps 4 -o tuned.npz
  assert_success
  run -0 py '
first, tuned = np.load(sys.argv[1]), np.load(sys.argv[2])
for k in ("normalisation_mean", "normalisation_std", "config"):
    assert np.array_equal(first[k], tuned[k]), k
training = json.loads(str(tuned["training"]))
assert training["init"] == "first.npz" and training["steps"] == 4, training
assert not np.array_equal(first["param/steps.0.linear.lower"], tuned["param/steps.0.linear.lower"])
print("ok")' first.npz tuned.npz
  assert_output ok
  run -0 tune --steps 4 --stop-after 2 -q --checkpoint run.ckpt -o half.npz
  run -0 "$SVR_BIN/flow-train" more.npz --window 16 --batch-size 4 --learning-rate 1e-4 --steps 4 -q \
    --resume run.ckpt -o resumed.npz
  cmp tuned.npz resumed.npz
}

@test "--init starts where the model ended: step 0's test NLL is the model's own" {
  run -0 train "$DATASET" --steps 3 -q -o first.npz
  run --separate-stderr "$SVR_BIN/flow-train" "$DATASET" --window 16 --batch-size 4 --init first.npz --steps 1 \
    -o tuned.npz
  assert_success
  run -0 py '
import re
first = json.loads(str(np.load(sys.argv[1])["training"]))["final_test_nll"]
start = float(re.search(r"step 0 \(initialised\)  test nll (\S+)", sys.argv[2]).group(1))
assert abs(start - first) < 1e-4 * abs(first), (start, first)
print("ok")' first.npz "$stderr"
  assert_output ok
}

@test "--init refuses a model of other labels, a missing file, and the architecture options" {
  run -0 train "$DATASET" --steps 1 -q -o first.npz
  run -0 "$SVR_BIN/bvh-import" -q --dataset "$SYN" --window 16 --style other -o other.npz
  run --separate-stderr "$SVR_BIN/flow-train" other.npz --window 16 --init first.npz -o out.npz
  assert_failure 1
  assert_error_line "first.npz" "other labels"
  run --separate-stderr "$SVR_BIN/flow-train" "$DATASET" --window 16 --init missing.npz -o out.npz
  assert_failure 1
  assert_error_line "missing.npz"
  run --separate-stderr "$SVR_BIN/flow-train" "$DATASET" --init first.npz --preset tiny -o out.npz
  assert_failure 2
  run --separate-stderr "$SVR_BIN/flow-train" "$DATASET" --init first.npz --resume first.npz -o out.npz
  assert_failure 2
  assert_no_output_file . out.npz
}

@test "a run that diverges stops: exit 1, one line, no model file, the checkpoint from before it kept" {
  need_numpy
  # At 20 times the default learning rate the tiny model's loss jumps from -377 to 800 and
  # stays there.
  fast=(--steps 60 --learning-rate 0.01 --final-learning-rate 0.01)
  run --separate-stderr train "$DATASET" -q "${fast[@]}" --checkpoint run.ckpt --checkpoint-every 1 \
    --log run.jsonl -o out.npz
  assert_failure 1
  assert_error_line "" "training diverged at step 21" "more than 1000 above its best" "the checkpoint of step 1 is kept"
  assert_no_output_file . out.npz
  run -0 jq -s 'last | .diverged == true and .step == 21 and .loss > 0' run.jsonl
  assert_output true
  run -0 py 'print(json.loads(str(np.load(sys.argv[1])["training"]))["steps"])' run.ckpt
  assert_output 1
  # Stopped before the guard's 20 steps are up, the run keeps the checkpoint from before too.
  run --separate-stderr train "$DATASET" "${fast[@]}" --stop-after 10 --checkpoint late.ckpt --checkpoint-every 1 \
    -o late.npz
  assert_success
  [[ $stderr == *"above its best; the checkpoint of step 1 is kept"* ]] || fail "no line on the kept checkpoint: $stderr"
  run -0 py 'print(json.loads(str(np.load(sys.argv[1])["training"]))["steps"])' late.ckpt
  assert_output 1
  # Resumed from the checkpoint of step 1, the guard keeps that step's best: the run diverges
  # at step 21 as before, not at a best made of the diverged losses.
  run -0 train "$DATASET" -q "${fast[@]}" --stop-after 1 --checkpoint first.ckpt -o first.npz
  run --separate-stderr train "$DATASET" -q "${fast[@]}" --resume first.ckpt --checkpoint first.ckpt -o resumed.npz
  assert_failure 1
  assert_error_line "" "training diverged at step 21" "the checkpoint of step 1 is kept"
  # Without the guard the run goes on to its last step.
  run -0 train "$DATASET" -q "${fast[@]}" --divergence-margin 0 -o out.npz
  [[ -s out.npz ]]
}

@test "usage errors: exit 2, one line" {
  run --separate-stderr train "$DATASET" --steps 0 -o out.npz
  assert_failure 2
  assert_usage_line "--steps"
  run --separate-stderr train "$DATASET" --latent cauchy -o out.npz
  assert_failure 2
  assert_usage_line "--latent"
  run --separate-stderr train "$DATASET" --learning-rate -1 -o out.npz
  assert_failure 2
  assert_usage_line "--learning-rate" "out of range"
  run --separate-stderr train "$DATASET" --content-balance 2 -o out.npz
  assert_failure 2
  assert_usage_line "--content-balance" "out of range"
  run --separate-stderr train "$DATASET" --bone-length-weight -1 -o out.npz
  assert_failure 2
  assert_usage_line "--bone-length-weight" "out of range"
  run --separate-stderr train "$DATASET" --free-rollout 0.5 --rollout 0 -o out.npz
  assert_failure 2
  assert_usage_line "--free-rollout needs --rollout above 0"
  run --separate-stderr train "$DATASET" --style-dropout 1.5 -o out.npz
  assert_failure 2
  assert_usage_line "--style-dropout" "out of range"
  run --separate-stderr train "$DATASET" --rollout 0 --rest-start 0.3 -o out.npz
  assert_failure 2
  assert_usage_line "--rest-start needs --rollout above 0"
  run --separate-stderr train "$DATASET" --rest-start -0.1 -o out.npz
  assert_failure 2
  assert_usage_line "--rest-start" "out of range"
  run --separate-stderr "$SVR_BIN/flow-train" --preset tiny "$DATASET" --window 10 --steps 1 -o out.npz
  assert_failure 2
  assert_usage_line "leaves no frame after the 10 context frames"
  assert_no_output_file . out.npz
}
