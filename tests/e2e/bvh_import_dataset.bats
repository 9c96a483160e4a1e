#!/usr/bin/env bats
# bvh-import --dataset FOLDER: the training dataset NPZ, its summary on stderr, the splits,
# determinism. The arrays are recounted with numpy by check_dataset.py. Failures of
# --dataset: bvh_import_errors.bats.

load helpers

setup_file() {
  setup_synthetic_file
}

setup() {
  make_work_dir
}

# Builds the dataset of the arguments into $T/$1 (the rest: bvh-import arguments), keeping
# the summary (stderr) in $T/$1.log; expects exit 0 and nothing on stdout.
build() {
  local out=$1
  shift
  run -0 --separate-stderr bvh_import "$@" -o "$T/$out"
  assert_output ""
  printf '%s\n' "$stderr" >"$T/$out.log"
  [[ -s $T/$out ]] || fail "$out not written"
}

# The lines of check_dataset.py on $T/$1 (a dataset), in $T/$1.check.
recount() {
  "$PY" "$E2E_DIR/check_dataset.py" "$T/$1" >"$T/$1.check" || fail "check_dataset.py $1 failed"
}

# The summary of $T/$1.log says what the arrays of $T/$1 hold: the clips, frames and windows
# lines begin with the recounted ones and every per-style row is there as recounted.
assert_summary_agrees() {
  local name=$1 line actual
  recount "$name"
  while IFS= read -r line; do
    case $line in
      files:* | "test clips:"*) continue ;;
      clips:* | frames* | windows:*)
        actual=$(grep -E "^${line%%:*}:" "$T/$name.log") || true
        [[ $actual == "$line" || $actual == "$line "* ]] ||
          fail "summary line '$actual' does not begin with the recounted '$line'"
        ;;
      *)
        grep -qxF -- "$line" "$T/$name.log" ||
          fail "summary has no per-style row '$line':"$'\n'"$(cat "$T/$name.log")"
        ;;
    esac
  done <"$T/$name.check"
}

check_value() { sed -n "s/^$2: //p" "$T/$1.check"; }

# --- the synthetic folder -----------------------------------------------------------------

@test "--dataset on the synthetic folder: seeded per-style split, summary on stderr, NPZ agrees" {
  need_numpy
  build ds.npz --dataset "$SYN"
  run -0 cat ds.npz.log
  assert_line --index 0 "bvh-import: 18 files from $SYN, seeded per-style split (fraction 0.100000, seed 1)"
  assert_line --index 1 --regexp '^clips: [0-9]+ train, [0-9]+ test, 0 dropped \(shorter than 16 frames, 0 frames\)$'
  assert_line --index 2 --regexp '^frames at 30 fps: [0-9]+ train, [0-9]+ test, [0-9]+ more in augmented copies$'
  assert_line --index 3 --regexp '^windows: [0-9]+ train, [0-9]+ test \(32 frames, a new one every 8; shorter clips one window\)$'
  assert_line --index 4 --regexp '^style +train clips +train frames +test clips +test frames +train windows +test windows$'
  assert_summary_agrees ds.npz
  [[ $(check_value ds.npz files) == 18 ]]
  # 10% of 6 clips per style rounds to one test clip per style.
  assert_line --index 1 --partial 'clips: 15 train, 3 test, 0 dropped'
  run -0 check_value ds.npz "test clips"
  assert_output --regexp '^neutral_[0-9_]+\.bvh old_[0-9_]+\.bvh proud_[0-9_]+\.bvh$'
}

@test "the synthetic dataset NPZ: arrays, dtypes and the mirrored / reversed copies of train clips" {
  need_numpy
  build ds.npz --dataset "$SYN"
  run -0 py '
z = np.load(sys.argv[1])
aug, test = z["clip_augmentation"], z["clip_test"]
print(str(z["format"]), int(z["version"]), float(z["fps"]), list(z["style_names"]), list(z["content_names"]))
print(z["poses"].dtype, z["displacements"].dtype, z["contacts"].dtype, z["windows"].dtype, z["mean"].dtype)
print(len(aug), [int((aug == a).sum()) for a in range(4)], int(test.sum()), int(test[aug != 0].sum()))
print(json.loads(str(z["options"]))["window"], json.loads(str(z["options"]))["mirror"], len(z["dropped_clips"]))' ds.npz
  assert_line --index 0 "stylevr-dataset 1 30.0 ['neutral', 'old', 'proud'] ['run', 'walk']"
  assert_line --index 1 "float32 float32 uint8 int32 float32"
  # 18 files, 15 train clips with 3 copies each (mirrored, reversed, both): 18 + 45.
  assert_line --index 2 "63 [18, 15, 15, 15] 3 0"
  assert_line --index 3 "32 True 0"
}

@test "--dataset is deterministic: the same command twice, and to stdout, gives the same bytes" {
  build one.npz --dataset "$SYN"
  build two.npz --dataset "$SYN"
  cmp one.npz two.npz
  bvh_import --dataset "$SYN" 2>/dev/null >stdout.npz
  cmp one.npz stdout.npz
  cmp one.npz.log two.npz.log
}

@test "-q silences the summary and changes nothing in the dataset" {
  build loud.npz --dataset "$SYN"
  [[ -s loud.npz.log ]]
  run -0 --separate-stderr bvh_import -q --dataset "$SYN" -o quiet.npz
  assert_output ""
  assert_no_stderr
  cmp loud.npz quiet.npz
  run -0 --separate-stderr bvh_import --quiet --dataset "$SYN" -o quiet2.npz
  assert_no_stderr
  cmp loud.npz quiet2.npz
}

@test "--split-seed changes the seeded split, one test clip per style still" {
  need_numpy
  build seed1.npz --dataset "$SYN"
  build seed7.npz --dataset "$SYN" --split-seed 7
  build seed7b.npz --dataset "$SYN" --split-seed 7
  cmp seed7.npz seed7b.npz
  run -0 head -1 seed7.npz.log
  assert_output "bvh-import: 18 files from $SYN, seeded per-style split (fraction 0.100000, seed 7)"
  assert_summary_agrees seed7.npz
  recount seed1.npz
  [[ $(check_value seed1.npz "test clips") != "$(check_value seed7.npz "test clips")" ]] ||
    fail "seeds 1 and 7 chose the same test clips: $(check_value seed7.npz "test clips")"
  run -0 check_value seed7.npz "test clips"
  assert_output --regexp '^neutral_[0-9_]+\.bvh old_[0-9_]+\.bvh proud_[0-9_]+\.bvh$'
}

@test "--test-list puts exactly the listed clips in the test split" {
  need_numpy
  printf 'neutral_01_000.bvh\r\nsome/folder/old_13_002.bvh\n\nproud_01_001.bvh  \n' >list.txt
  build listed.npz --dataset "$SYN" --test-list list.txt
  run -0 head -1 listed.npz.log
  assert_output "bvh-import: 18 files from $SYN, test list list.txt"
  assert_summary_agrees listed.npz
  run -0 check_value listed.npz "test clips"
  assert_output "neutral_01_000.bvh old_13_002.bvh proud_01_001.bvh"
}

@test "a folder with aberman_test_files.txt is split by that list" {
  need_numpy
  mkdir clips
  cp "$SYN"/*.bvh clips/
  printf 'old_01_000.bvh\nold_01_001.bvh\n' >clips/aberman_test_files.txt
  build official.npz --dataset clips
  run -0 head -1 official.npz.log
  assert_output "bvh-import: 18 files from clips, test list clips/aberman_test_files.txt"
  assert_summary_agrees official.npz
  run -0 check_value official.npz "test clips"
  assert_output "old_01_000.bvh old_01_001.bvh"
}

@test "--no-mirror --no-reverse: no augmented copies; --no-mirror alone: reversed copies only" {
  need_numpy
  build plain.npz --dataset "$SYN" --no-mirror --no-reverse
  run -0 grep '^frames' plain.npz.log
  assert_output --regexp ' 0 more in augmented copies$'
  assert_summary_agrees plain.npz
  build reversed.npz --dataset "$SYN" --no-mirror
  assert_summary_agrees reversed.npz
  run -0 py 'print(sorted(set(np.load(sys.argv[1])["clip_augmentation"].tolist())),
               sorted(set(np.load(sys.argv[2])["clip_augmentation"].tolist())))' plain.npz reversed.npz
  assert_output "[0] [0, 2]"
}

@test "--window, --stride and --min-frames shape the windows and drop the short clips" {
  need_numpy
  # The synthetic clips have 38, 48 and 58 frames at 30 fps: 40 drops the 6 of 38.
  build shaped.npz --dataset "$SYN" --window 16 --stride 4 --min-frames 40
  run -0 sed -n 2,4p shaped.npz.log
  assert_line --index 0 --regexp '^clips: [0-9]+ train, [0-9]+ test, 6 dropped \(shorter than 40 frames, 228 frames\)$'
  assert_line --index 2 --regexp '\(16 frames, a new one every 4; shorter clips one window\)$'
  assert_summary_agrees shaped.npz
  [[ $(check_value shaped.npz files) == 12 ]]
  run -0 py 'o = json.loads(str(np.load(sys.argv[1])["options"]))
print(o["window"], o["stride"], o["min_frames"], o["dropped_frames"], len(np.load(sys.argv[1])["dropped_clips"]))' shaped.npz
  assert_output "16 4 40 228 6"
}

@test "--stitch run: each style's training runs joined into one longer clip, with its copies" {
  need_numpy
  build stitched.npz --dataset "$SYN" --stitch run
  assert_summary_agrees stitched.npz
  [[ $(check_value stitched.npz files) == 18 ]] || fail "stitched clips counted as imported files"
  run -0 py 'z = np.load(sys.argv[1])
names, aug, test = z["clip_names"], z["clip_augmentation"], z["clip_test"]
frames, content = z["clip_frames"], z["clip_content"]
run = list(z["content_names"]).index("run")
sources = [i for i in range(len(names)) if aug[i] == 0 and content[i] == run]
stitched = [i for i in range(len(names)) if aug[i] == 4]
print(sorted(set(aug.tolist())), len(stitched), bool(all(content[stitched] == run)), bool(not test[stitched].any()))
for i in stitched:
    joined = str(names[i]).split(": ", 1)[1].split("+")
    style = str(names[i]).split(": ")[1].split("_")[0]
    train = sorted(str(names[k]) for k in sources if not test[k] and str(names[k]).startswith(style + "_"))
    longest = max(frames[k] for k in sources if str(names[k]) in train)
    print(str(names[i]).startswith("stitched 1: "), sorted(joined) == train, bool(frames[i] > longest))
print(json.loads(str(z["options"]))["stitch_contents"])' stitched.npz
  assert_line --index 0 "[0, 1, 2, 3, 4, 5, 6, 7] 3 True True"
  for i in 1 2 3; do assert_line --index $i "True True True"; done
  assert_line --index 4 "['run']"
  # Without --stitch the dataset is what it was: no stitched clips.
  build plain.npz --dataset "$SYN"
  run -0 py 'print(int((np.load(sys.argv[1])["clip_augmentation"] >= 4).sum()))' plain.npz
  assert_output "0"
}

@test "--stitch-copies 2 joins each style's runs in two orders; the same command gives the same bytes" {
  need_numpy
  build two.npz --dataset "$SYN" --stitch run --stitch-copies 2
  build again.npz --dataset "$SYN" --stitch run --stitch-copies 2
  cmp "$T/two.npz" "$T/again.npz"
  run -0 py 'z = np.load(sys.argv[1]); names = [str(n) for n in z["clip_names"][z["clip_augmentation"] == 4]]
print(len(names), sum(n.startswith("stitched 2: ") for n in names))' two.npz
  assert_output "6 3"
}

@test "--stitch of a content the folder lacks fails with one line naming the contents; no file" {
  run -1 --separate-stderr bvh_import --dataset "$SYN" --stitch run,kick -o "$T/bad.npz"
  assert_output ""
  [[ $stderr == "bvh-import: error: no clips of content 'kick' to stitch (contents: run, walk)" ]] ||
    fail "stderr: $stderr"
  [[ ! -e $T/bad.npz ]] || fail "a file was written"
  run -2 --separate-stderr bvh_import --dataset "$SYN" --stitch run --stitch-copies 0 -o "$T/bad.npz"
  [[ $(printf '%s\n' "$stderr" | wc -l) == 1 && $stderr == bvh-import:*--stitch-copies* ]] || fail "stderr: $stderr"
  run -2 --separate-stderr bvh_import --stitch run "$SYN/neutral_13_000.bvh"
  [[ $stderr == bvh-import:*--dataset* ]] || fail "stderr: $stderr"
}

# --- the shared data ------------------------------------------------------------------------

@test "--dataset on mocap_xia: the official test list, 56 test clips, summary agrees with the NPZ" {
  need_xia
  need_numpy
  build xia.npz --dataset "$XIA"
  run -0 cat xia.npz.log
  assert_line --index 0 "bvh-import: 572 files from $XIA, test list $XIA/aberman_test_files.txt"
  assert_line --index 1 --regexp '^clips: [0-9]+ train, 56 test, [0-9]+ dropped \(shorter than 16 frames, [0-9]+ frames\)$'
  assert_summary_agrees xia.npz
  # The test split is exactly the 56 files of the official list.
  run -0 check_value xia.npz "test clips"
  [[ $output == "$(LC_ALL=C sort "$XIA/aberman_test_files.txt" | tr -d '\r' | paste -sd ' ')" ]] ||
    fail "test clips differ from aberman_test_files.txt: $output"
  run -0 py 'z = np.load(sys.argv[1]); print(int(z["clip_test"].sum()), len(z["style_names"]), len(z["content_names"]))' xia.npz
  assert_output "56 8 6"
  # Every file is a kept clip or a dropped one.
  local kept dropped
  kept=$(check_value xia.npz files)
  dropped=$(sed -n 's/^clips: .* \([0-9]*\) dropped.*/\1/p' xia.npz.log)
  [[ $((kept + dropped)) == 572 ]] || fail "$kept kept + $dropped dropped != 572 files"
}

@test "--dataset on mocap_xia --stitch run: one run a style, longer than any Xia run, no test clip in it" {
  need_xia
  need_numpy
  build xia_stitched.npz --dataset "$XIA" --stitch run
  assert_summary_agrees xia_stitched.npz
  run -0 py 'z = np.load(sys.argv[1]); s = z["clip_augmentation"] == 4
test = set(str(n) for n in z["clip_names"][z["clip_test"] == 1])
joined = [p for n in z["clip_names"][s] for p in str(n).split(": ", 1)[1].split("+")]
print(int(s.sum()), int(z["clip_frames"][s].min()) > 58, len(joined), bool(test.isdisjoint(joined)))' xia_stitched.npz
  # 72 Xia runs: 8 in the test split, 3 dropped as shorter than 16 frames.
  assert_output "8 True 61 True"
}

@test "--dataset on mocap_xia is deterministic" {
  need_xia
  bvh_import -q --dataset "$XIA" -o one.npz
  bvh_import -q --dataset "$XIA" -o two.npz
  cmp one.npz two.npz
}

@test "--dataset on bandai_namco_motiondataset_1: 105 files, seeded split, summary agrees with the NPZ" {
  need_bandai
  need_numpy
  build bandai.npz --dataset "$BANDAI"
  run -0 cat bandai.npz.log
  assert_line --index 0 "bvh-import: 105 files from $BANDAI, seeded per-style split (fraction 0.100000, seed 1)"
  assert_summary_agrees bandai.npz
  [[ $(check_value bandai.npz files) == 105 ]]
  run -0 py 'z = np.load(sys.argv[1]); print(len(z["style_names"]), sorted(z["content_names"].tolist()))' bandai.npz
  assert_output "15 ['dash', 'run', 'walk', 'walk-back', 'walk-left', 'walk-right']"
}
