#!/usr/bin/env bats
# make -C examples paper-table end to end, quickly: two tiny models trained for a few steps
# on the synthetic clips stand in for FlowSMM and an ablation; classifiers trained on the
# same clips. Checks the table and the PNG plots.

load helpers

setup_file() {
  setup_synthetic_file
}

setup() {
  make_work_dir
  command -v gnuplot >/dev/null || skip "gnuplot not found: skipping the paper-table plots (Debian package gnuplot-nox)"
  command -v make >/dev/null || skip "make not found"
  ROOT=$(cd "$E2E_DIR/../.." && pwd)
}

@test "paper-table: the table with FlowSMM, an ablation and the real line, and three PNG plots" {
  "$SVR_BIN/bvh-import" -q --dataset "$SYN" --window 16 --test-fraction 0.3 -o dataset.npz
  mkdir models ablations
  "$SVR_BIN/flow-train" -q --preset tiny --window 16 --batch-size 8 --steps 20 --seed 1 --context-noise 1 \
    --rest-start 0.5 --evaluate-every 10 dataset.npz --log models/tiny.log.jsonl -o models/tiny.npz
  "$SVR_BIN/flow-train" -q --preset tiny --window 16 --batch-size 8 --steps 20 --seed 1 --context-noise 1 \
    --rollout 0 --evaluate-every 10 --latent gaussian-mixture dataset.npz --log ablations/gaussian-mixture.log.jsonl \
    -o ablations/gaussian-mixture.npz
  # An ablation that diverges (at 20 times the learning rate): flow-train stops it, and the
  # table reports its log.
  run -1 "$SVR_BIN/flow-train" -q --preset tiny --window 16 --batch-size 8 --steps 60 --seed 1 --context-noise 1 \
    --single-actnorm --learning-rate 0.01 --final-learning-rate 0.01 --evaluate-every 10 dataset.npz \
    --log ablations/single-actnorm.log.jsonl -o ablations/single-actnorm.npz
  vars=(BIN="$SVR_BIN" OUT="$T/out" PAPER="$T/paper" EVAL_CLIPS="$SYN" FLOWSMM="$T/models/tiny.npz"
        CLASSIFIERS="$T/classifiers.npz" ABLATIONS="$T/ablations" EVAL_IMPORT="--test-fraction 0.3" LEAVE_OUT=)
  run -0 make -s -C "$ROOT/examples" classifiers "${vars[@]}"
  [[ -f classifiers.npz ]] || fail "make classifiers wrote no classifiers.npz"
  run -0 make -s -C "$ROOT/examples" paper-table "${vars[@]}"
  table=$(cat paper/table.md)
  flowsmm="| FlowSMM (default model) | 20 | own rollouts, latent noise 0.5, 50% from a standstill, gait clock,"
  flowsmm+=" foot contact 15 |"
  [[ $table == *"$flowsmm"* ]] ||
    fail "no FlowSMM row: $table"
  [[ $table == *"| Gaussian-mixture latent | 20 | data's, noise up to 1, gait clock, foot contact 15 |"* ]] || fail "no ablation row: $table"
  [[ $table == *"single actnorm (no model file; its log stops at step 21, diverged: flow-train stopped it"* ]] ||
    fail "no diverged ablation: $table"
  [[ $table == *"| real data (reference) |"* ]] || fail "no real-data row: $table"
  [[ $table == *"| real data | real test clips |"* ]] || fail "no real motion row: $table"
  [[ $table == *"Made by \`make -C examples paper-table\` on "*" cores, "*" UTC"* ]] || fail "no machine or date: $table"
  for plot in nll style-codes confusion; do
    [[ -s paper/$plot.png ]] || fail "no paper/$plot.png"
    [[ $(head -c 4 "paper/$plot.png" | od -An -c | tr -d ' ') == '211PNG' ]] || fail "paper/$plot.png is not a PNG"
  done
  grep -q '"Gaussian-mixture latent, test"' paper/nll.dat || fail "no test NLL series of the ablation"
}
