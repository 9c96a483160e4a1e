#!/usr/bin/env bats
# bvh-import, one file at a time: the good paths (JSON, NPZ, NPY, stdin, built-in and user
# joint maps, labels, frame rate, contacts, atomic output, closed pipes, --help/--version).
# Bad input and usage errors: bvh_import_errors.bats. Datasets: bvh_import_dataset.bats.

load helpers

setup_file() {
  setup_synthetic_file
}

setup() {
  make_work_dir
  CLIP=$SYN/neutral_01_000.bvh  # 150 frames at 120 fps: 38 frames at 30 fps
}

# The user joint map of the renamed synthetic rig: skeleton21 name -> rig name.
declare -gA RIG=(
  [Hips]=pelvis [LeftUpLeg]=thigh_l [LeftLeg]=calf_l [LeftFoot]=foot_l [LeftToeBase]=ball_l
  [RightUpLeg]=thigh_r [RightLeg]=calf_r [RightFoot]=foot_r [RightToeBase]=ball_r
  [Spine]=spine_01 [Spine1]=spine_02 [Neck1]=neck_01 [Head]=head
  [LeftArm]=upperarm_l [LeftForeArm]=lowerarm_l [LeftHand]=hand_l [LeftHandIndex1]=index_01_l
  [RightArm]=upperarm_r [RightForeArm]=lowerarm_r [RightHand]=hand_r [RightHandIndex1]=index_01_r
)

# Copies the synthetic clip $1 to $2 with the ROOT / JOINT names of RIG.
make_rig_clip() {
  local script="" name
  for name in "${!RIG[@]}"; do
    script+="s/^\([[:space:]]*\(ROOT\|JOINT\)\) $name\$/\1 ${RIG[$name]}/;"
  done
  sed "$script" "$1" >"$2"
  ! grep -Eq '^[[:space:]]*(ROOT|JOINT) (Hips|LeftHand|RightToeBase)$' "$2" || fail "sed did not rename"
}

# Writes the joint map of RIG to $1; $2 (optional) is the "metres_per_unit" member.
write_rig_map() {
  local unit=${2-'"metres_per_unit": 0.05644444444444444, '} joints="" name
  for name in "${!RIG[@]}"; do joints+="${joints:+, }\"$name\": \"${RIG[$name]}\""; done
  echo "{\"name\": \"my-rig\", $unit\"joints\": {$joints}}" >"$1"
}

# --- JSON -------------------------------------------------------------------------------

@test "a Xia clip imports as a JSON motion stream: 21 joints at 30 fps, labels, contacts, source" {
  need_xia
  need_jq
  local frames120
  frames120=$(awk -F, '$1 == "angry_01_000.bvh" { print $7 }' "$XIA/labels.csv")
  [[ $frames120 == 360 ]] || fail "labels.csv gives $frames120 frames for angry_01_000.bvh"
  run -0 --separate-stderr bvh_import "$XIA/angry_01_000.bvh"
  assert_no_stderr
  echo "$output" >"$T/clip.json"
  jq -e . "$T/clip.json" >/dev/null || fail "not valid JSON"
  run -0 jq -r '[.format, .version, .fps, (.skeleton.joints | length), (.skeleton.parents | length),
                 (.positions | length), ([.positions[] | length] | unique | tostring),
                 ([.positions[][] | length] | unique | tostring),
                 (.labels.style.names | tostring), (.labels.content.names | tostring),
                 ([.labels.style.index[], .labels.content.index[]] | unique | tostring),
                 (.labels.style.index | length), (.contacts.joints | tostring),
                 (.contacts.flags | length), ([.contacts.flags[] | length] | unique | tostring),
                 ([.contacts.flags[][]] | unique | tostring), .metadata.source] | join(" ")' \
    "$T/clip.json"
  # 360 frames at 120 fps: every 4th frame, ceil(360 / 4) = 90 frames.
  assert_output 'stylevr-motion 1 30 21 21 90 [21] [3] ["angry"] ["walk"] [0] 90 ["LeftFoot","LeftToeBase","RightFoot","RightToeBase"] 90 [4] [0,1] angry_01_000.bvh'
  run -0 jq -c '.skeleton.joints, .skeleton.parents' "$T/clip.json"
  assert_line --index 0 '["Hips","LeftUpLeg","LeftLeg","LeftFoot","LeftToeBase","RightUpLeg","RightLeg","RightFoot","RightToeBase","Spine","Spine1","Neck1","Head","LeftArm","LeftForeArm","LeftHand","LeftHandIndex1","RightArm","RightForeArm","RightHand","RightHandIndex1"]'
  assert_line --index 1 '[-1,0,1,2,3,0,5,6,7,0,9,10,11,10,13,14,15,10,17,18,19]'
}

@test "a synthetic clip imports as JSON: 150 frames at 120 fps become ceil(150/4) = 38 at 30 fps" {
  need_jq
  run -0 --separate-stderr bvh_import "$CLIP"
  assert_no_stderr
  echo "$output" >"$T/clip.json"
  run -0 jq -r '[.format, .version, .fps, (.skeleton.joints | length), (.positions | length),
                 ([.positions[][] | length] | unique | tostring), (.root | length),
                 (.displacements | length), (.displacements[0] | tostring),
                 .labels.style.names[0], .labels.content.names[0], (.contacts.flags | length),
                 .metadata.source] | join(" ")' "$T/clip.json"
  assert_output 'stylevr-motion 1 30 21 38 [3] 38 38 [0,0,0] neutral walk 38 neutral_01_000.bvh'
  # The floor is moved to y = 0: the mean of the toes' 5% height quantiles.
  run -0 jq '.positions as $p | [4, 8] | map(. as $j | [$p[][$j][1]] | sort | .[(length - 1) * 0.05 | floor])
             | add / 2 | fabs < 1e-6' "$T/clip.json"
  assert_output true
  # Run content (CC 13) from the name of a run clip.
  run -0 --separate-stderr bvh_import "$SYN/old_13_002.bvh"
  run -0 jq -r '.labels.style.names[0] + " " + .labels.content.names[0] + " " + .metadata.source' <<<"$output"
  assert_output 'old run old_13_002.bvh'
}

@test "-i FILE gives the same bytes as the positional FILE" {
  bvh_import "$CLIP" >"$T/positional.json"
  bvh_import -i "$CLIP" >"$T/option.json"
  bvh_import --input "$CLIP" -o "$T/output.json"
  cmp "$T/positional.json" "$T/option.json"
  cmp "$T/positional.json" "$T/output.json"
}

# --- stdin ------------------------------------------------------------------------------

@test "stdin ('-' and no file) gives the bytes of the path, with metadata.source \"stdin\"" {
  bvh_import "$CLIP" >"$T/path.json"
  # Standard input has no file name: the labels must be given.
  bvh_import --style neutral --content walk - <"$CLIP" >"$T/dash.json"
  bvh_import --style neutral --content walk <"$CLIP" >"$T/none.json"
  cat "$CLIP" | bvh_import --style neutral --content walk >"$T/pipe.json"
  cmp "$T/dash.json" "$T/none.json"
  cmp "$T/dash.json" "$T/pipe.json"
  [[ $(grep -c '"source":"neutral_01_000.bvh"' "$T/path.json") == 1 ]]
  sed 's/"source":"neutral_01_000.bvh"/"source":"stdin"/' "$T/path.json" >"$T/expected.json"
  cmp "$T/expected.json" "$T/dash.json"
}

@test "a Xia clip from stdin gives the bytes of the path but for metadata.source" {
  need_xia
  bvh_import "$XIA/angry_01_000.bvh" | sed 's/"source":"angry_01_000.bvh"/"source":"stdin"/' >"$T/expected.json"
  bvh_import --style angry --content walk - <"$XIA/angry_01_000.bvh" >"$T/dash.json"
  bvh_import --style angry --content walk <"$XIA/angry_01_000.bvh" >"$T/none.json"
  cmp "$T/expected.json" "$T/dash.json"
  cmp "$T/expected.json" "$T/none.json"
}

@test "stdin without --style/--content fails: labels cannot come from a file name (stdin)" {
  run -1 --separate-stderr bvh_import - <"$CLIP"
  assert_error_line stdin "cannot tell style and content from the file name" "give --style and --content"
  assert_output ""
  run -1 --separate-stderr bvh_import <"$CLIP"
  assert_error_line stdin "give --style and --content"
}

# --- NPZ / NPY --------------------------------------------------------------------------

@test "-o out.npz (format from the extension), --format npz and --format npy -o x.npy load in numpy" {
  need_numpy
  cd "$T"
  run -0 --separate-stderr bvh_import "$CLIP" -o out.npz
  assert_no_stderr
  assert_output ""
  bvh_import --format npz "$CLIP" >stdout.npz
  cmp out.npz stdout.npz
  bvh_import --format npy "$CLIP" -o x.npy
  [[ $(head -c 6 x.npy | od -An -c | tr -d ' ') == '223NUMPY' ]] || fail "x.npy is not NPY"
  run -0 py '
z = np.load(sys.argv[1]); x = np.load(sys.argv[2])
p = z["positions"]
print(str(z["format"]), int(z["version"]), float(z["fps"]), p.shape, p.dtype)
print(x.shape, x.dtype, np.array_equal(x, p))
print(list(z["style_names"]), list(z["content_names"]), z["style"].shape, z["contacts"].shape,
      json.loads(str(z["metadata"]))["source"])' out.npz x.npy
  assert_line --index 0 "stylevr-motion 1 30.0 (38, 21, 3) float32"
  assert_line --index 1 "(38, 21, 3) float32 True"
  assert_line --index 2 "['neutral'] ['walk'] (38,) (38, 4) neutral_01_000.bvh"
}

@test "a Xia clip as NPZ and NPY: positions (90,21,3) float32, fps 30, equal to the JSON positions" {
  need_xia
  need_numpy
  cd "$T"
  bvh_import "$XIA/angry_01_000.bvh" -o out.npz
  bvh_import "$XIA/angry_01_000.bvh" --format npy -o x.npy
  bvh_import "$XIA/angry_01_000.bvh" -o out.json
  run -0 py '
z = np.load(sys.argv[1]); x = np.load(sys.argv[2]); j = json.load(open(sys.argv[3]))
p = z["positions"]
print(p.shape, p.dtype, float(z["fps"]), x.shape, x.dtype, np.array_equal(x, p),
      np.array_equal(np.array(j["positions"], dtype=np.float32), p))' out.npz x.npy out.json
  assert_output "(90, 21, 3) float32 30.0 (90, 21, 3) float32 True True"
}

@test "an explicit --format wins over the output's extension" {
  cd "$T"
  bvh_import --format npz "$CLIP" -o looks-like.json
  [[ $(head -c 4 looks-like.json | od -An -tx1 | tr -d ' ') == 504b0304 ]] || fail "not a ZIP"
  bvh_import --format json "$CLIP" -o looks-like.npz
  [[ $(head -c 1 looks-like.npz) == '{' ]] || fail "not JSON"
}

# --- Bandai-Namco -----------------------------------------------------------------------

@test "a Bandai-Namco clip imports through the detected bandai-namco map, labels from its name" {
  need_bandai
  need_jq
  local clip=$BANDAI/dataset-1_walk-back_old_001.bvh
  run -0 --separate-stderr bvh_import "$clip"
  assert_no_stderr
  echo "$output" >"$T/auto.json"
  run -0 jq -r '[.fps, (.skeleton.joints | length), ([.positions[][] | length] | unique | tostring),
                 .labels.style.names[0], .labels.content.names[0], .metadata.source] | join(" ")' "$T/auto.json"
  assert_output '30 21 [3] old walk-back dataset-1_walk-back_old_001.bvh'
  bvh_import --joint-map bandai-namco "$clip" >"$T/explicit.json"
  cmp "$T/auto.json" "$T/explicit.json"
}

@test "a Bandai-Namco clip: its standing height is that of a person (centimetres to metres)" {
  need_bandai
  need_jq
  run -0 bvh_import "$BANDAI/dataset-1_walk_normal_001.bvh"
  # Head height at the first frame, metres.
  run -0 jq '.positions[0][12][1] | . > 1.2 and . < 1.8' <<<"$output"
  assert_output true
}

@test "a Bandai-Namco clip with --joint-map cmu fails, naming the CMU joints it lacks" {
  need_bandai
  run -1 --separate-stderr bvh_import --joint-map cmu "$BANDAI/dataset-1_walk_normal_001.bvh" -o "$T/out.json"
  assert_error_line "$BANDAI/dataset-1_walk_normal_001.bvh" "required joint 'LeftUpLeg'" "of joint map 'cmu' is missing from the skeleton"
  assert_no_output_file "$T" out.json
}

# --- a user joint map -------------------------------------------------------------------

@test "a renamed (non-CMU) skeleton imports through a user joint map, equal to the original clip" {
  need_jq
  mkdir "$T/rig"
  make_rig_clip "$CLIP" "$T/rig/neutral_01_000.bvh"
  write_rig_map "$T/rig/map.json"
  jq -e '.joints | length == 21' "$T/rig/map.json"
  bvh_import "$CLIP" >"$T/original.json"
  run -0 --separate-stderr bvh_import --joint-map "$T/rig/map.json" "$T/rig/neutral_01_000.bvh"
  assert_no_stderr
  echo "$output" >"$T/rig.json"
  # Same positions (and everything else: the output skeleton has the 21 standard names).
  run -0 jq -n --slurpfile a "$T/original.json" --slurpfile b "$T/rig.json" \
    '$a[0].positions == $b[0].positions and $a[0] == $b[0] and ($a[0].positions | length) == 38'
  assert_output true
}

@test "the renamed skeleton without a joint map fails with a message naming --joint-map" {
  mkdir "$T/rig"
  make_rig_clip "$CLIP" "$T/rig/neutral_01_000.bvh"
  run -1 --separate-stderr bvh_import "$T/rig/neutral_01_000.bvh" -o "$T/out.json"
  assert_error_line "$T/rig/neutral_01_000.bvh" "skeleton matches no built-in joint map" "--joint-map"
  assert_output ""
  assert_no_output_file "$T" out.json
}

@test "a joint map without metres_per_unit needs --metres-per-unit, which then gives the same positions" {
  mkdir "$T/rig"
  make_rig_clip "$CLIP" "$T/rig/neutral_01_000.bvh"
  write_rig_map "$T/rig/map.json" ""
  run -1 grep -q metres_per_unit "$T/rig/map.json"
  run -1 --separate-stderr bvh_import --joint-map "$T/rig/map.json" "$T/rig/neutral_01_000.bvh" -o "$T/out.json"
  assert_error_line "$T/rig/neutral_01_000.bvh" "length unit" "--metres-per-unit"
  assert_no_output_file "$T" out.json
  bvh_import "$CLIP" >"$T/original.json"
  bvh_import --joint-map "$T/rig/map.json" --metres-per-unit 0.05644444444444444 \
    "$T/rig/neutral_01_000.bvh" >"$T/rig.json"
  cmp "$T/original.json" "$T/rig.json"
}

@test "a joint map point {\"joint\", \"offset\"} is a point fixed in that joint: the hand tip from the hand" {
  need_numpy
  mkdir "$T/rig"
  make_rig_clip "$CLIP" "$T/rig/neutral_01_000.bvh"
  write_rig_map "$T/rig/map.json"
  # The OFFSET of index_01_l (from hand_l), in BVH units.
  local offset
  offset=$(awk '/JOINT index_01_l$/ { found = 1 } found && $1 == "OFFSET" { print $2 ", " $3 ", " $4; exit }' \
    "$T/rig/neutral_01_000.bvh")
  [[ -n $offset ]] || fail "no OFFSET for index_01_l"
  sed "s/\"LeftHandIndex1\": \"index_01_l\"/\"LeftHandIndex1\": {\"joint\": \"hand_l\", \"offset\": [$offset]}/" \
    "$T/rig/map.json" >"$T/rig/point.json"
  grep -q '"offset"' "$T/rig/point.json" || fail "sed did not make the point"
  cd "$T"
  bvh_import --joint-map rig/map.json rig/neutral_01_000.bvh -o joint.npz
  bvh_import --joint-map rig/point.json rig/neutral_01_000.bvh -o point.npz
  run -0 py '
a = np.load(sys.argv[1])["positions"]; b = np.load(sys.argv[2])["positions"]
print(a.shape == b.shape, float(np.abs(a - b).max()) < 1e-5, float(np.abs(a[:, 16] - a[:, 15]).max()) > 0.01)' joint.npz point.npz
  assert_output "True True True"
}

@test "--metres-per-unit scales every position of a CMU clip" {
  need_numpy
  cd "$T"
  bvh_import "$CLIP" -o default.npz
  bvh_import --metres-per-unit 0.1 "$CLIP" -o scaled.npz
  run -0 py '
a = np.load(sys.argv[1])["positions"]; b = np.load(sys.argv[2])["positions"]
print(bool(np.allclose(b, a * (0.1 / 0.05644444444444444), rtol=1e-5, atol=1e-6)))' default.npz scaled.npz
  assert_output True
}

# --- labels -----------------------------------------------------------------------------

@test "an unlabelled file name (walk.bvh) fails without --style/--content and imports with them" {
  need_jq
  cp "$CLIP" "$T/walk.bvh"
  cd "$T"
  run -1 --separate-stderr bvh_import walk.bvh -o out.json
  assert_error_line walk.bvh "cannot tell style and content from the file name" "give --style and --content"
  assert_no_output_file . out.json
  # One of the two is not enough.
  run -1 --separate-stderr bvh_import --style happy walk.bvh -o out.json
  assert_error_line walk.bvh "give --style and --content"
  assert_no_output_file . out.json
  run -0 --separate-stderr bvh_import --style happy --content stroll walk.bvh -o out.json
  assert_no_stderr
  run -0 jq -r '[.labels.style.names[0], .labels.content.names[0], .metadata.source, (.positions | length)] | join(" ")' out.json
  assert_output 'happy stroll walk.bvh 38'
}

@test "--style and --content override the labels of a labelled file name, one at a time" {
  need_jq
  run -0 bvh_import --style proud "$CLIP"
  run -0 jq -r '.labels.style.names[0] + " " + .labels.content.names[0]' <<<"$output"
  assert_output 'proud walk'
  run -0 bvh_import --content run "$CLIP"
  run -0 jq -r '.labels.style.names[0] + " " + .labels.content.names[0]' <<<"$output"
  assert_output 'neutral run'
}

# --- frame rate ---------------------------------------------------------------------------

@test "--fps 60 and --fps 120 keep every 2nd / every frame of a 120 fps clip; --fps 25 interpolates" {
  need_jq
  run -0 bvh_import --fps 60 "$CLIP"
  run -0 jq -r '"\(.fps) \(.positions | length)"' <<<"$output"
  assert_output '60 75'
  run -0 bvh_import --fps 120 "$CLIP"
  run -0 jq -r '"\(.fps) \(.positions | length)"' <<<"$output"
  assert_output '120 150'
  # 149 / 120 s at 25 fps: frames at 0, 0.04, ... 1.24 s.
  run -0 bvh_import --fps 25 "$CLIP"
  run -0 jq -r '"\(.fps) \(.positions | length)"' <<<"$output"
  assert_output '25 32'
}

@test "--fps 30 of a 120 fps clip picks every 4th source frame (compared with --fps 120)" {
  need_numpy
  cd "$T"
  bvh_import --fps 120 "$CLIP" -o all.npz
  bvh_import "$CLIP" -o every4.npz
  # x and z are the same numbers; y differs by the floor, which is measured on each output.
  run -0 py '
a = np.load(sys.argv[1])["positions"][::4]; b = np.load(sys.argv[2])["positions"]
dy = b[..., 1] - a[..., 1]
print(a.shape, b.shape, np.array_equal(a[..., [0, 2]], b[..., [0, 2]]), float(np.ptp(dy)) < 1e-6)' all.npz every4.npz
  assert_output "(38, 21, 3) (38, 21, 3) True True"
}

# Xia and Bandai-Namco files state their frame time rounded: 0.008333 (120 fps) and
# 0.0333333 (30 fps). The clip must keep every 4th / every frame, not lose its last one.
@test "a rounded Frame Time 0.008333 is 120 fps: 189 frames give ceil(189/4) = 48 frames, as with 1/120" {
  need_jq
  local m
  m=$(motion_line "$SYN/neutral_01_001.bvh")
  head -n $((m + 2 + 189)) "$SYN/neutral_01_001.bvh" | sed 's/^Frames: .*/Frames: 189/' >"$T/exact.bvh"
  sed 's/^Frame Time: .*/Frame Time: 0.008333/' "$T/exact.bvh" >"$T/rounded.bvh"
  grep -qx 'Frame Time: 0.008333' "$T/rounded.bvh"
  bvh_import --style neutral --content walk "$T/exact.bvh" >"$T/exact.json"
  bvh_import --style neutral --content walk "$T/rounded.bvh" >"$T/rounded.json"
  run -0 jq '.positions | length' "$T/exact.json"
  assert_output 48
  run -0 jq '.positions | length' "$T/rounded.json"
  assert_output 48
  # The same source frames are kept (0, 4, 8, ...), not interpolated between.
  run -0 jq -n --slurpfile a "$T/exact.json" --slurpfile b "$T/rounded.json" '$a[0].positions == $b[0].positions'
  assert_output true
}

@test "Xia clips of every length keep ceil(frames_at_120/4) frames (labels.csv)" {
  need_xia
  need_jq
  local name frames got
  # 360, 141, 278, 271 and 19 frames: every remainder modulo 4, and the shortest clip.
  for name in angry_01_000.bvh angry_04_000.bvh angry_01_002.bvh angry_01_001.bvh angry_26_000.bvh; do
    frames=$(awk -F, -v f="$name" '$1 == f { print $7 }' "$XIA/labels.csv")
    got=$(bvh_import "$XIA/$name" | jq '.positions | length')
    [[ $got == $(((frames + 3) / 4)) ]] ||
      fail "$name: $frames frames at 120 fps gave $got frames at 30 fps, expected $(((frames + 3) / 4))"
  done
}

@test "a Bandai-Namco clip (Frame Time 0.0333333, 30 fps) keeps all its frames (labels.csv)" {
  need_bandai
  need_jq
  local name=dataset-1_walk_normal_001.bvh frames got
  frames=$(awk -F, -v f="$name" '$1 == f { print $7 }' "$BANDAI/labels.csv")
  [[ -n $frames ]] || fail "$name not in labels.csv"
  got=$(bvh_import "$BANDAI/$name" | jq '.positions | length')
  [[ $got == "$frames" ]] || fail "$name: $frames frames at 30 fps gave $got frames at 30 fps"
}

# --- contacts -----------------------------------------------------------------------------

@test "foot contacts follow --contact-speed and --contact-height" {
  need_jq
  run -0 bvh_import --contact-speed 100 --contact-height 10 "$CLIP"
  run -0 jq -c '[.contacts.flags[][]] | unique' <<<"$output"
  assert_output '[1]'
  run -0 bvh_import --contact-speed 0 "$CLIP"
  run -0 jq -c '[.contacts.flags[][]] | unique' <<<"$output"
  assert_output '[0]'
}

@test "a Xia walk has planted and lifted feet with the default contact thresholds" {
  need_xia
  need_jq
  run -0 bvh_import "$XIA/angry_01_000.bvh"
  # Per foot joint: some frames in contact, some not.
  run -0 jq -c '[range(4) as $k | [.contacts.flags[][$k]] | unique] | unique' <<<"$output"
  assert_output '[[0,1]]'
}

# --- input forms ----------------------------------------------------------------------------

@test "CRLF line ends, a UTF-8 byte order mark and frames wrapped over two lines read the same" {
  mkdir "$T/crlf" "$T/bom" "$T/wrap"
  sed 's/$/\r/' "$CLIP" >"$T/crlf/neutral_01_000.bvh"
  { printf '\xef\xbb\xbf'; cat "$CLIP"; } >"$T/bom/neutral_01_000.bvh"
  awk -v m="$(motion_line "$CLIP")" 'NR > m + 2 {
      n = split($0, v, " "); h = int(n / 2); a = ""; b = ""
      for (i = 1; i <= h; i++) a = a v[i] " "
      for (i = h + 1; i <= n; i++) b = b v[i] " "
      print a; print b; next } { print }' "$CLIP" >"$T/wrap/neutral_01_000.bvh"
  (($(wc -l <"$T/wrap/neutral_01_000.bvh") > $(wc -l <"$CLIP") + 100))
  bvh_import "$CLIP" >"$T/expected.json"
  local variant
  for variant in crlf bom wrap; do
    bvh_import "$T/$variant/neutral_01_000.bvh" >"$T/$variant.json"
    cmp "$T/expected.json" "$T/$variant.json" || fail "$variant differs"
  done
}

# --- output -------------------------------------------------------------------------------

@test "-o writes the file whole with mode 0644 and replaces an existing one, leaving no temp file" {
  cd "$T"
  echo old >out.json
  run -0 --separate-stderr bvh_import "$CLIP" -o out.json
  assert_output ""
  assert_no_stderr
  bvh_import "$CLIP" | cmp - out.json
  [[ $(stat -c %a out.json) == 644 ]] || fail "mode $(stat -c %a out.json)"
  [[ $(ls -A) == out.json ]] || fail "other files: $(ls -A)"
}

@test "a failed run leaves an existing output file as it was" {
  cd "$T"
  echo old >out.json
  : >empty.bvh
  run -1 --separate-stderr bvh_import --style a --content b empty.bvh -o out.json
  assert_error_line empty.bvh:1 "empty file"
  [[ $(cat out.json) == old ]] || fail "out.json changed"
  [[ $(ls -A | sort | tr '\n' ' ') == "empty.bvh out.json " ]] || fail "other files: $(ls -A)"
}

@test "-o into a missing folder or onto a folder fails with one line and leaves no temp file" {
  cd "$T"
  run -1 --separate-stderr bvh_import "$CLIP" -o missing/out.json
  assert_error_line missing/out.json "cannot create output"
  [[ ! -e missing ]]
  mkdir taken
  run -1 --separate-stderr bvh_import "$CLIP" -o taken
  assert_error_line taken "cannot write output" "Is a directory"
  [[ $(ls -A) == taken ]] || fail "left behind: $(ls -A)"
  [[ -z $(ls -A taken) ]] || fail "taken/ not empty"
}

# Runs `bvh-import ARGS... | READER` (READER: a shell command) under pipefail; the output
# is "status N", bvh-import's exit status, then whatever bvh-import wrote on stderr.
pipe_into() {
  local reader=$1
  shift
  run -0 bash -c 'reader=$1 stderr_file=$2; shift 2
    set -o pipefail
    "$@" 2>"$stderr_file" | eval "$reader"
    echo "status ${PIPESTATUS[0]}"
    cat "$stderr_file"' _ "$reader" "$BATS_TEST_TMPDIR/pipe.stderr" "$SVR_BIN/bvh-import" "$@"
}

@test "a closed pipe: bvh-import | head -c 100 exits 0 and says nothing on stderr" {
  local size i
  # 230 frames at 120 fps, kept at 240 fps: far more than a pipe buffer (64 KiB).
  size=$(bvh_import --fps 240 "$SYN/neutral_01_002.bvh" | wc -c)
  ((size > 300000)) || fail "output of $size bytes is too small to fill a pipe"
  for i in 1 2 3; do
    pipe_into 'head -c 100 >/dev/null' --fps 240 "$SYN/neutral_01_002.bvh"
    assert_output "status 0"
  done
  # A reader that reads nothing at all, and binary output.
  pipe_into true --fps 240 "$SYN/neutral_01_002.bvh"
  assert_output "status 0"
  pipe_into 'head -c 10 >/dev/null' --fps 240 --format npz "$SYN/neutral_01_002.bvh"
  assert_output "status 0"
}

@test "a closed pipe on a large Xia clip: exit 0, nothing on stderr" {
  need_xia
  local big
  big=$(awk -F, 'NR > 1 && $7 > max { max = $7; f = $1 } END { print f }' "$XIA/labels.csv")
  [[ -f $XIA/$big ]] || fail "no largest clip found in labels.csv"
  pipe_into 'head -c 100 >/dev/null' --fps 120 "$XIA/$big"
  assert_output "status 0"
}

@test "JSON to a terminal is allowed (binary output is not: see bvh_import_errors.bats)" {
  command -v script >/dev/null || skip "script (util-linux) not found: skipping the terminal test"
  run -0 script -qec "'$SVR_BIN/bvh-import' '$CLIP'" /dev/null </dev/null
  assert_output --partial '{"format": "stylevr-motion", "version": 1,'
  run -0 script -qec "'$SVR_BIN/bvh-import' '$CLIP' -o '$T/out.npz'" /dev/null </dev/null
  assert_output ""
  [[ -s $T/out.npz ]]
}

# --- help and version ---------------------------------------------------------------------

@test "--help exits 0 and prints the usage with the options" {
  run -0 --separate-stderr bvh_import --help
  assert_no_stderr
  assert_line --index 1 'Usage: bvh-import [OPTIONS] [file]'
  local option
  for option in -h,--help --version -i,--input -o,--output --format -q,--quiet --joint-map \
    --metres-per-unit --fps --style --content --contact-speed --contact-height --dataset \
    --test-list --test-fraction --window --stride --min-frames --no-mirror --no-reverse --split-seed; do
    assert_line --regexp "^ +$option( |$)"
  done
  assert_output --partial 'json,npz,npy'
  run -0 bvh_import -h
  assert_line --index 1 'Usage: bvh-import [OPTIONS] [file]'
}

@test "--version prints one version line and exits 0" {
  run -0 --separate-stderr bvh_import --version
  assert_no_stderr
  assert_output --regexp '^bvh-import \(StyleVR toolkit\) [0-9]+\.[0-9]+\.[0-9]+$'
  [[ ${#lines[@]} == 1 ]]
}
