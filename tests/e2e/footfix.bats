#!/usr/bin/env bats
# footfix end to end: foot sliding removed on retargeted streams and on positions, the
# report, and bad input.

load helpers

setup_file() {
  setup_synthetic_file
  export CLIP=$BATS_FILE_TMPDIR/walk.json RIGGED=$BATS_FILE_TMPDIR/rigged.json
  "$SVR_BIN/bvh-import" -q "$SYN/old_01_000.bvh" -o "$CLIP"
  "$SVR_BIN/retarget" -q "$CLIP" -o "$RIGGED"
}

setup() {
  TOOL=footfix
  make_work_dir
}

footfix() { "$SVR_BIN/footfix" "$@"; }

sliding() { jq -r ".metadata.footfix.sliding_$1_m_per_s" "$2"; }

@test "a retargeted clip: sliding goes down, bone lengths and rotations stay right" {
  need_numpy
  # Through the stream's stances alone (the synthetic feet move on along the floor between
  # them, where --floor-height would grow the stances).
  run --separate-stderr -0 footfix "$RIGGED" --floor-height 0 -o out.json
  [[ $stderr == "footfix: foot sliding "*" cm/s over "*" contact runs (the stream's contacts)"* ]] ||
    fail "log line: $stderr"
  # The ankles stand still; the toes turn about them as the synthetic feet turn while flat.
  before=$(sliding before out.json) after=$(sliding after out.json)
  awk -v b="$before" -v a="$after" 'BEGIN { exit !(a < 0.3 * b && a < 0.02) }' ||
    fail "sliding $before -> $after m/s"
  run -0 py '
m = json.load(open(sys.argv[1]))
q, p = np.array(m["rotations"]), np.array(m["positions"])
parents, offsets = m["skeleton"]["parents"], np.array(m["skeleton"]["offsets"])
assert np.abs(np.linalg.norm(q, axis=2) - 1).max() < 1e-5
for j in range(1, len(parents)):
    assert np.abs(np.linalg.norm(p[:, j] - p[:, parents[j]], axis=1) - np.linalg.norm(offsets[j])).max() < 1e-4
print("ok")' out.json
  assert_output ok
}

@test "a positions-only stream is fixed in its positions" {
  run -0 footfix "$CLIP" --detect -o out.json
  run -0 jq -e '(.rotations == null) and (.positions | length) > 0 and .metadata.footfix.contacts == "detected"' out.json
  awk -v b="$(sliding before out.json)" -v a="$(sliding after out.json)" 'BEGIN { exit !(a <= b) }'
}

# The issue's bound, on real data: after footfix, an imported Xia walk slides no more than
# the real clips of the same style and content did before.
@test "a real Xia walk after footfix slides less than the real walks of its style" {
  need_xia
  for clip in old_01_000 old_01_001 old_01_002; do
    "$SVR_BIN/bvh-import" -q "$XIA/$clip.bvh" | "$SVR_BIN/retarget" -q | footfix -q --detect -o "$clip.json"
  done
  real=$(jq -s '[.[].metadata.footfix.sliding_before_m_per_s] | add / length' old_01_00?.json)
  fixed=$(jq -s '[.[].metadata.footfix.sliding_after_m_per_s] | add / length' old_01_00?.json)
  printf '# foot sliding of 3 Xia old walks: %s cm/s real, %s cm/s after footfix\n' \
    "$(awk -v v="$real" 'BEGIN { print 100 * v }')" "$(awk -v v="$fixed" 'BEGIN { print 100 * v }')" >&3
  awk -v r="$real" -v f="$fixed" 'BEGIN { exit !(f <= r) }'
}

@test "bad input: one error line, exit 1 or 2, no output file" {
  run --separate-stderr footfix "$RIGGED" --hand-window 4 -o out.json
  assert_failure 2
  assert_usage_line "--hand-window"
  run --separate-stderr footfix "$CLIP" --joint-map cmu -o out.json
  assert_failure 2
  assert_usage_line "--joint-map" "no rotations"
  jq '(.skeleton.joints, .contacts.joints) |= map(if . == "LeftFoot" then "ankle_l" else . end)' "$RIGGED" >renamed.json
  run --separate-stderr footfix renamed.json -o out.json
  assert_failure 1
  assert_error_line "renamed.json: skeleton" "LeftFoot" "--joint-map"
  jq 'del(.fps)' "$CLIP" >nofps.json
  run --separate-stderr footfix nofps.json -o out.json
  assert_failure 1
  assert_error_line "nofps.json: fps" "frame rate"
  assert_no_output_file . out.json
}
