#!/usr/bin/env bats
# bvh-import on bad input (exit 1) and bad usage (exit 2): one line on stderr,
# "bvh-import: error: WHAT (WHERE)", and with -o out.json neither out.json nor a temporary
# .out.json.* left in the folder.

load helpers

setup_file() {
  setup_synthetic_file
}

setup() {
  make_work_dir
  # A copy of a synthetic clip, the base of the broken ones; named as the test likes.
  BASE=$SYN/neutral_01_000.bvh
  M=$(motion_line "$BASE")          # MOTION; Frames: at M+1, Frame Time: at M+2
  F=$(declared_frames "$BASE")      # 150
  C=$(channel_count "$BASE")        # 96: 6 for the root, 3 for each of 30 joints
  FRAME5=$((M + 2 + 5))             # the line of frame 5
  [[ -n $M && $F -ge 10 && $C -gt 6 ]] || fail "unexpected synthetic clip: MOTION $M, $F frames, $C channels"
}

# Runs bvh-import on $1 (in $T) with labels given, so that only the BVH can fail; expects
# exit 1, one error line at $2 (WHERE) saying the rest, and no out.json.
import_fails() {
  local file=$1 where=$2
  shift 2
  run -1 --separate-stderr bvh_import --style neutral --content walk "$file" -o out.json
  assert_output ""
  assert_error_line "$where" "$@"
  assert_no_output_file "$T" out.json
}

# --- broken BVH files ---------------------------------------------------------------------

@test "BVH frame with a value missing (wrong channel count in a frame line): exit 1, names frame and counts" {
  sed "${FRAME5}s/^[^ ]* //" "$BASE" >short_frame.bvh
  import_fails short_frame.bvh "short_frame.bvh:$FRAME5" "frame 5 of $F has $((C - 1)) values, expected $C"
}

@test "BVH frame with a value too many: exit 1, names frame and counts" {
  sed "${FRAME5}s/\$/ 0.5/" "$BASE" >long_frame.bvh
  import_fails long_frame.bvh "long_frame.bvh:$FRAME5" "frame 5 of $F has $((C + 1)) values, expected $C"
}

@test "BVH without a MOTION section: exit 1" {
  head -n $((M - 1)) "$BASE" >no_motion.bvh
  import_fails no_motion.bvh "no_motion.bvh:$M" "missing MOTION section"
}

@test "BVH with 'Frames: 0': exit 1" {
  sed 's/^Frames: .*/Frames: 0/' "$BASE" >zero_frames.bvh
  import_fails zero_frames.bvh "zero_frames.bvh:$((M + 1))" "zero frames: 'Frames: 0'"
}

@test "BVH with 'Frames: abc': exit 1" {
  sed 's/^Frames: .*/Frames: abc/' "$BASE" >bad_frames.bvh
  import_fails bad_frames.bvh "bad_frames.bvh:$((M + 1))" "bad frame count 'Frames: abc'"
}

@test "BVH with a NaN frame value: exit 1, names the value" {
  sed "${FRAME5}s/^[^ ]* /NaN /" "$BASE" >nan.bvh
  import_fails nan.bvh "nan.bvh:$FRAME5" "frame 5 of $F: value 'NaN' is NaN or Inf"
}

@test "BVH with an Inf frame value (and one out of double range): exit 1, names the value" {
  sed "${FRAME5}s/^[^ ]* /-inf /" "$BASE" >inf.bvh
  import_fails inf.bvh "inf.bvh:$FRAME5" "frame 5 of $F: value '-inf' is NaN or Inf"
  sed "${FRAME5}s/^[^ ]* /1e999 /" "$BASE" >huge.bvh
  import_fails huge.bvh "huge.bvh:$FRAME5" "frame 5 of $F: value '1e999' is NaN or Inf"
}

@test "BVH with a token that is not a number in a frame: exit 1, names the token" {
  sed "${FRAME5}s/^[^ ]* /1.5x /" "$BASE" >token.bvh
  import_fails token.bvh "token.bvh:$FRAME5" "frame 5 of $F: value '1.5x' is not a number"
}

@test "BVH with a negative Frame Time: exit 1" {
  sed 's/^Frame Time: .*/Frame Time: -0.008333/' "$BASE" >negative_time.bvh
  import_fails negative_time.bvh "negative_time.bvh:$((M + 2))" "frame time must be positive, found '-0.008333'"
}

@test "BVH with a zero Frame Time: exit 1" {
  sed 's/^Frame Time: .*/Frame Time: 0/' "$BASE" >zero_time.bvh
  import_fails zero_time.bvh "zero_time.bvh:$((M + 2))" "frame time must be positive, found '0'"
}

@test "BVH with fewer frames than declared: exit 1, both counts named" {
  sed '$d' "$BASE" >fewer.bvh
  import_fails fewer.bvh "fewer.bvh:$((M + 1))" "fewer frames than declared: 'Frames: $F' but the file ends after $((F - 1)) frames"
}

@test "BVH with more frames than declared: exit 1" {
  sed "s/^Frames: .*/Frames: $((F - 1))/" "$BASE" >more.bvh
  import_fails more.bvh "more.bvh:$((M + 2 + F))" "more frame values than 'Frames: $((F - 1))' declares"
}

@test "BVH whose CHANNELS count does not match the channel names: exit 1" {
  local line
  line=$(grep -n 'CHANNELS 3 Zrotation Yrotation Xrotation' "$BASE" | head -1 | cut -d: -f1)
  sed "${line}s/CHANNELS 3 Zrotation Yrotation Xrotation/CHANNELS 3 Zrotation Yrotation/" "$BASE" >channels.bvh
  import_fails channels.bvh "channels.bvh:$line" "'CHANNELS 3' lists 2 channel names"
}

@test "BVH with an unknown channel name: exit 1, names it" {
  local line
  line=$(grep -n 'CHANNELS 3 Zrotation Yrotation Xrotation' "$BASE" | head -1 | cut -d: -f1)
  sed "${line}s/Xrotation/Wrotation/" "$BASE" >channel_name.bvh
  import_fails channel_name.bvh "channel_name.bvh:$line" "unknown channel 'Wrotation'"
}

@test "BVH with unbalanced braces (a '}' missing, a '}' too many): exit 1" {
  # The ROOT's closing brace is the line before MOTION.
  [[ $(sed -n "$((M - 1))p" "$BASE") == "}" ]] || fail "line $((M - 1)) is not the ROOT's '}'"
  sed "$((M - 1))d" "$BASE" >unclosed.bvh
  import_fails unclosed.bvh "unclosed.bvh:$((M - 1))" "unbalanced braces: ROOT 'Hips' opened at line 2 is not closed before MOTION"
  sed "$((M - 1))s/^}\$/}\n}/" "$BASE" >extra.bvh
  import_fails extra.bvh "extra.bvh:$M" "unbalanced braces: '}' without an open '{'"
}

@test "an empty BVH file: exit 1" {
  : >empty.bvh
  import_fails empty.bvh "empty.bvh:1" "empty file"
}

@test "a file that is not BVH (a PNG header, a JSON document): exit 1, missing HIERARCHY" {
  printf '\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\0\x10' >image.bvh
  import_fails image.bvh "image.bvh:1" "missing HIERARCHY: the file starts with"
  bvh_import "$BASE" >motion.bvh  # a motion stream, not BVH
  import_fails motion.bvh "motion.bvh:1" "missing HIERARCHY: the file starts with '{\"format\":"
}

@test "a missing input file: exit 1, names the file" {
  import_fails missing.bvh missing.bvh "cannot open: No such file or directory"
}

@test "a directory as input: exit 1" {
  mkdir clips.bvh
  import_fails clips.bvh clips.bvh "is a directory, expected a file"
}

@test "broken BVH on stdin: the place is stdin:LINE" {
  run -1 --separate-stderr bvh_import --style neutral --content walk -o out.json - < <(sed 's/^Frames: .*/Frames: 0/' "$BASE")
  assert_error_line "stdin:$((M + 1))" "zero frames"
  assert_no_output_file "$T" out.json
}

# --- skeleton and labels ------------------------------------------------------------------

@test "a skeleton missing a required joint (LeftHand renamed): the message names the joint" {
  sed 's/^\([[:space:]]*JOINT\) LeftHand$/\1 LeftPalm/' "$BASE" >neutral_01_000.bvh
  grep -q 'JOINT LeftPalm$' neutral_01_000.bvh || fail "sed did not rename LeftHand"
  run -1 --separate-stderr bvh_import --joint-map cmu neutral_01_000.bvh -o out.json
  assert_error_line neutral_01_000.bvh "required joint 'LeftHand' of joint map 'cmu' is missing from the skeleton"
  assert_no_output_file "$T" out.json
  # Without --joint-map no built-in map fits: the message points at --joint-map.
  run -1 --separate-stderr bvh_import neutral_01_000.bvh -o out.json
  assert_error_line neutral_01_000.bvh "--joint-map"
  assert_no_output_file "$T" out.json
}

@test "a file name with no labels and no --style/--content: exit 1" {
  cp "$BASE" happy_walk_01.bvh
  run -1 --separate-stderr bvh_import happy_walk_01.bvh -o out.json
  assert_error_line happy_walk_01.bvh "cannot tell style and content from the file name" "--style and --content"
  assert_no_output_file "$T" out.json
  # A Xia-like name with an unknown style or a content index out of 01..28.
  cp "$BASE" happy_01_000.bvh
  cp "$BASE" neutral_29_000.bvh
  local name
  for name in happy_01_000.bvh neutral_29_000.bvh; do
    run -1 --separate-stderr bvh_import "$name" -o out.json
    assert_error_line "$name" "cannot tell style and content from the file name"
    assert_no_output_file "$T" out.json
  done
}

# --- joint maps -----------------------------------------------------------------------------

# A valid joint map of the CMU names, to break.
write_cmu_map() {
  local joints="" name
  for name in Hips LeftUpLeg LeftLeg LeftFoot LeftToeBase RightUpLeg RightLeg RightFoot \
    RightToeBase Spine Spine1 Neck1 Head LeftArm LeftForeArm LeftHand LeftHandIndex1 RightArm \
    RightForeArm RightHand RightHandIndex1; do
    joints+="${joints:+, }\"$name\": \"$name\""
  done
  echo "{\"name\": \"mine\", \"metres_per_unit\": 0.05644444444444444, \"joints\": {$joints}}" >"$1"
}

@test "the valid joint map that the next tests break imports the clip" {
  write_cmu_map map.json
  run -0 --separate-stderr bvh_import --joint-map map.json "$BASE" -o out.json
  assert_no_stderr
  bvh_import "$BASE" | cmp - out.json
}

@test "a malformed (truncated) joint map: exit 1, names the JSON error and the file" {
  write_cmu_map full.json
  head -c 120 full.json >map.json
  run -1 --separate-stderr bvh_import --joint-map map.json "$BASE" -o out.json
  assert_error_line map.json "malformed JSON in joint map"
  assert_no_output_file "$T" out.json
}

@test "a joint map missing one of the 21 joints: exit 1, names the joint" {
  write_cmu_map full.json
  sed 's/, "LeftForeArm": "LeftForeArm"//' full.json >map.json
  run -1 grep -q LeftForeArm map.json
  run -1 --separate-stderr bvh_import --joint-map map.json "$BASE" -o out.json
  assert_error_line map.json "joint map does not say which joint is 'LeftForeArm'"
  assert_no_output_file "$T" out.json
}

@test "a joint map naming an unknown joint: exit 1, names it" {
  write_cmu_map full.json
  sed 's/"Hips": "Hips"/"Tail": "LowerBack", "Hips": "Hips"/' full.json >map.json
  run -1 --separate-stderr bvh_import --joint-map map.json "$BASE" -o out.json
  assert_error_line map.json "unknown joint 'Tail' in joint map" "the joints are Hips, LeftUpLeg"
  assert_no_output_file "$T" out.json
}

@test "a joint map whose metres_per_unit is negative (or zero): exit 1" {
  write_cmu_map full.json
  sed 's/"metres_per_unit": [0-9.]*/"metres_per_unit": -0.05/' full.json >map.json
  run -1 --separate-stderr bvh_import --joint-map map.json "$BASE" -o out.json
  assert_error_line map.json '"metres_per_unit" must be a positive number, not -0.05'
  assert_no_output_file "$T" out.json
  sed 's/"metres_per_unit": [0-9.]*/"metres_per_unit": 0/' full.json >zero.json
  run -1 --separate-stderr bvh_import --joint-map zero.json "$BASE" -o out.json
  assert_error_line zero.json '"metres_per_unit" must be a positive number, not 0'
}

@test "a joint map whose source joint is not in the skeleton: exit 1, names it" {
  write_cmu_map full.json
  sed 's/"LeftHand": "LeftHand"/"LeftHand": "hand_l"/' full.json >map.json
  run -1 --separate-stderr bvh_import --joint-map map.json "$BASE" -o out.json
  assert_error_line "$BASE" "required joint 'hand_l' of joint map 'mine' is missing from the skeleton"
  assert_no_output_file "$T" out.json
}

@test "a joint map that is neither a built-in name nor a file: exit 1" {
  run -1 --separate-stderr bvh_import --joint-map no-such-map "$BASE" -o out.json
  assert_error_line no-such-map "cannot open joint map"
  assert_no_output_file "$T" out.json
}

# --- datasets -------------------------------------------------------------------------------

@test "--dataset on a folder with no .bvh files: exit 1" {
  mkdir nothing
  echo "not motion" >nothing/readme.txt
  run -1 --separate-stderr bvh_import --dataset nothing -o ds.npz
  assert_error_line nothing "folder holds no .bvh files"
  assert_no_output_file "$T" ds.npz
}

@test "--dataset on a missing folder: exit 1" {
  run -1 --separate-stderr bvh_import --dataset no-such-folder -o ds.npz
  assert_error_line no-such-folder "not a folder"
  assert_no_output_file "$T" ds.npz
}

@test "--dataset with a --test-list naming a file not in the folder: exit 1, names it" {
  printf 'neutral_01_000.bvh\nhappy_01_000.bvh\n' >test.txt
  run -1 --separate-stderr bvh_import --dataset "$SYN" --test-list test.txt -o ds.npz
  assert_error_line test.txt "test list names 'happy_01_000.bvh', which is not in the folder"
  assert_no_output_file "$T" ds.npz
}

@test "--dataset with a missing --test-list file: exit 1" {
  run -1 --separate-stderr bvh_import --dataset "$SYN" --test-list no-such-list.txt -o ds.npz
  assert_error_line no-such-list.txt "cannot open test list"
  assert_no_output_file "$T" ds.npz
}

@test "--dataset with one broken clip in the folder: exit 1, names that file and line" {
  mkdir clips
  cp "$SYN"/*.bvh clips/
  sed "${FRAME5}s/^[^ ]* /nan /" "$BASE" >clips/old_13_001.bvh
  run -1 --separate-stderr bvh_import --dataset clips -o ds.npz
  assert_error_line "clips/old_13_001.bvh:$FRAME5" "value 'nan' is NaN or Inf"
  assert_no_output_file "$T" ds.npz
}

# --- usage errors (exit 2) ------------------------------------------------------------------

# Expects exit 2, one line ending in the --help hint and saying the rest, no out.json.
usage_fails() {
  local -a args=()
  while [[ $1 != "--" ]]; do args+=("$1"); shift; done
  shift
  run -2 --separate-stderr bvh_import "${args[@]}"
  assert_output ""
  assert_usage_line "$@"
  assert_no_output_file "$T" out.json
}

@test "an unknown option: exit 2" {
  usage_fails --frobnicate "$BASE" -o out.json -- "The following argument was not expected: --frobnicate"
}

@test "--fps 0: exit 2" {
  usage_fails --fps 0 "$BASE" -o out.json -- "--fps:" "'0' is out of range"
}

@test "--fps abc: exit 2" {
  usage_fails --fps abc "$BASE" -o out.json -- "--fps:" "abc"
}

@test "--format xml: exit 2, names the encodings" {
  usage_fails --format xml "$BASE" -o out.json -- "--format: xml not in {json,npz,npy}"
}

@test "--window without --dataset: exit 2" {
  usage_fails --window 16 "$BASE" -o out.json -- "--window requires --dataset"
}

@test "--no-mirror without --dataset: exit 2" {
  usage_fails --no-mirror "$BASE" -o out.json -- "--no-mirror requires --dataset"
}

@test "--dataset with --format json (or npy): exit 2" {
  usage_fails --dataset "$SYN" --format json -o out.json -- "a dataset is written as NPZ only, not as json"
  usage_fails --dataset "$SYN" --format npy -o out.json -- "a dataset is written as NPZ only, not as npy"
}

@test "--split-seed -1 (wrapped by CLI11 alone) and one past 64 bits (clamped): exit 2" {
  usage_fails --dataset "$SYN" --split-seed -1 -o out.json -- "--split-seed: '-1' is not a whole number"
  usage_fails --dataset "$SYN" --split-seed 18446744073709551616 -o out.json -- "--split-seed:" "18446744073709551616"
}

@test "--metres-per-unit 0 and --test-fraction 0.95: exit 2" {
  usage_fails --metres-per-unit 0 "$BASE" -o out.json -- "--metres-per-unit:"
  usage_fails --dataset "$SYN" --test-fraction 0.95 -o out.json -- "--test-fraction:" "0.95"
}

@test "two input files: exit 2" {
  usage_fails "$BASE" "$SYN/old_01_000.bvh" -o out.json -- "The following argument was not expected: $SYN/old_01_000.bvh"
}

@test "binary output to a terminal is refused: exit 2 (script gives the tool a tty)" {
  command -v script >/dev/null || skip "script (util-linux) not found: skipping the terminal test"
  local format
  for format in npz npy; do
    run -2 script -qec "'$SVR_BIN/bvh-import' --format $format '$BASE'" /dev/null </dev/null
    # The terminal shows stderr, with its CR LF line end, and nothing else.
    [[ ${#lines[@]} == 1 ]] || fail "expected one line on the terminal, got: $output"
    [[ ${lines[0]%$'\r'} == "bvh-import: error: refusing to write binary output to a terminal; redirect it or give -o FILE (see 'bvh-import --help')" ]] ||
      fail "unexpected message: $output"
  done
  # A dataset (always NPZ) too.
  run -2 script -qec "'$SVR_BIN/bvh-import' -q --dataset '$SYN'" /dev/null </dev/null
  [[ ${#lines[@]} == 1 && $output == "bvh-import: error: refusing to write binary output to a terminal"* ]] ||
    fail "unexpected terminal output: $output"
}
