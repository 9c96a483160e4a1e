#!/usr/bin/env bats
# The generation pipeline end to end with the default model:
#   traj-draw-import PATH | velocity-design --style S --gait walk | flow-sample
# from each example path of examples/paths/ and for every style of the model; and the
# physical quality of generated motion against real Xia test clips.

load helpers

PATHS=$E2E_DIR/../../examples/paths

setup() {
  TOOL=flow-sample
  make_work_dir
}

# Generates along $1 in style $2; checks the motion lasts as designed and follows the
# drawn path: its root within 10 cm of the path's polyline, and so are its hips.
generate_along() {
  "$SVR_BIN/traj-draw-import" -q "$1" -o path.json || fail "cannot import $1"
  "$SVR_BIN/velocity-design" -q path.json --style "$2" --gait walk >control.json || fail "no control for $1 in style $2"
  "$SVR_BIN/flow-sample" -q control.json --seed 1 -o motion.npz || fail "flow-sample failed on $1 in style $2"
  py '
p, c, m = json.load(open(sys.argv[1])), json.load(open(sys.argv[2])), np.load(sys.argv[3])
frames = len(c["root"])
assert m["positions"].shape == (frames, 21, 3) and np.isfinite(m["positions"]).all(), m["positions"].shape
assert {m["style_names"][i] for i in m["style"]} == {sys.argv[4]}
path = np.asarray(p["root"])[:, :2]
def distance_to_path(q):
    a, ab = path[:-1], path[1:] - path[:-1]
    t = np.clip(((q[:, None] - a) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-12), 0, 1)
    return np.linalg.norm(q[:, None] - (a + t[..., None] * ab), axis=2).min(1).max()
root, hips = distance_to_path(m["root"][:, :2]), distance_to_path(m["positions"][:, 0, [0, 2]])
assert root < 0.1 and hips < 0.1, "root %.3f m, hips %.3f m from the drawn path" % (root, hips)
assert m["positions"][:, :, 1].min() > -0.1, "below the floor"' path.json control.json motion.npz "$2" ||
    fail "bad motion along $1 in style $2"
}

@test "every example path, drawn in every format, becomes a motion that follows it" {
  need_numpy
  for path in "$PATHS"/figure-eight.svg "$PATHS"/walk.csv "$PATHS"/square.json "$PATHS"/controller.vrlog; do
    generate_along "$path" proud
  done
}

@test "every style of the default model generates along a drawn path" {
  need_numpy
  run -0 py 'print(" ".join(np.load(sys.argv[1])["style_names"]))' "$E2E_DIR/../../examples/models/default.npz"
  for style in $output; do
    generate_along "$PATHS/figure-eight.svg" "$style"
  done
}

@test "real data: generated walks keep bone lengths within 5% and jitter within 1.5 times the data's" {
  need_xia
  need_jq
  for style in angry childlike depressed neutral old proud sexy strutting; do
    "$SVR_BIN/bvh-import" -q "$XIA/${style}_01_000.bvh" -o "real_$style.json"
    "$SVR_BIN/flow-sample" -q "real_$style.json" -t 0 -o "generated_$style.json"
    "$SVR_BIN/motion-eval" -q --no-classifiers "generated_$style.json" --reference "real_$style.json" \
      --json "eval_$style.json"
  done
  # Means over the clips: bones against the real clip's, jitter over the real clip's.
  run -0 jq -s -c '{bones: (map(.motions[0].bone_deviation_percent) | add / length),
                    jitter_ratio: (map(.motions[0].jitter_ratio) | add / length)}' eval_*.json
  echo "$output" >&3
  run -0 jq -e '.bones < 5 and .jitter_ratio < 1.5' <<<"$output"
}

# footfix on generated motion: the feet of a generated walk creep while they stand; after
# footfix a foot is planted in nearly every frame (real walks: 90%), the feet slide at under
# 60% of the speed they did, and the model's own poses (--smooth 0) shake no more than a
# fifth more; the low-passed poses flow-sample writes by default, fixed, shake less than
# the model's own.
@test "footfix plants the feet of a generated walk" {
  need_jq
  "$SVR_BIN/traj-draw-import" -q "$PATHS/walk.csv" | "$SVR_BIN/velocity-design" -q --style neutral --gait walk \
    >control.json
  "$SVR_BIN/flow-sample" -q --seed 1 --smooth 0 control.json -o generated.npz
  "$SVR_BIN/flow-sample" -q --seed 1 control.json -o smoothed.npz
  "$SVR_BIN/footfix" -q generated.npz -o fixed.npz
  "$SVR_BIN/footfix" -q smoothed.npz -o smoothed_fixed.npz
  run -0 "$SVR_BIN/motion-eval" -q --no-classifiers generated.npz fixed.npz smoothed.npz smoothed_fixed.npz
  echo "$output" | jq -c '.motions[] | {name, foot_sliding_cm_s, planted_share, jitter_m_s3}' >&3
  jq -e '.motions as [$before, $after, $smooth, $smooth_after] |
    ([[$before, $after], [$smooth, $smooth_after]] | all(.[1].planted_share >= 0.85 and
      .[1].planted_share > .[0].planted_share and .[1].foot_sliding_cm_s < 0.6 * .[0].foot_sliding_cm_s)) and
    $after.jitter_m_s3 < 1.2 * $before.jitter_m_s3 and $smooth_after.jitter_m_s3 < $before.jitter_m_s3' \
    <<<"$output" || fail "footfix: $output"
}

# make -C examples demo, the job of the README's first set-up command: on the Xia clips (or,
# without them, on synthetic clips) every drawn path and the restyled clip end as an
# animated character in a GLB file, its one animation as long as its motion; the Khronos
# validator passes them all when the glTF clients are installed.
@test "make demo: every example path and the restyled clip end as a GLB character as long as its motion" {
  command -v make >/dev/null || skip "make not found"
  run -0 make -s -C "$E2E_DIR/../../examples" demo BIN="$SVR_BIN" OUT="$T/out" DATA="$SVR_SHARED_DATA"
  local motions=(proud_figure_eight.json old_walk_run-1.npz old_walk_run-2.npz depressed_square.json
    angry_controller.json proud_walk_as_old.json)
  for motion in "${motions[@]}"; do
    py '
import struct
motion, glb = sys.argv[1], sys.argv[2]
frames = len(np.load(motion)["positions"]) if motion.endswith(".npz") else len(json.load(open(motion))["positions"])
data = open(glb, "rb").read()
magic, version, length = struct.unpack_from("<4sII", data)
assert magic == b"glTF" and version == 2 and length == len(data), (magic, version, length, len(data))
chunk, kind = struct.unpack_from("<I4s", data, 12)
gltf = json.loads(data[20:20 + chunk])
animations = gltf["animations"]
assert len(animations) == 1 and len(gltf["skins"]) == 1, (len(animations), len(gltf["skins"]))
times = gltf["accessors"][animations[0]["samplers"][0]["input"]]
duration = (frames - 1) / 30
assert times["count"] == frames and abs(times["max"][0] - duration) < 1e-3, (times, frames)' \
      "out/$motion" "out/${motion%.*}.glb" || fail "out/${motion%.*}.glb is not a character of $motion's length"
  done
  if command -v node >/dev/null && [[ -d $CLIENTS_DIR/node_modules ]]; then
    run -0 gltf_validate out/*.glb
  else
    echo "# glTF clients not installed: the demo's GLB files were not validated" >&3
  fi
}

# make -C examples drawn-paths (the README's figures along drawn paths): every example path
# in every style, walked and run, two seeds; the walks are recognised as walks.
@test "make drawn-paths: every example path in every style, walked and run, with motion-eval's reports" {
  need_jq
  command -v make >/dev/null || skip "make not found"
  run -0 make -s -C "$E2E_DIR/../../examples" drawn-paths BIN="$SVR_BIN" OUT="$T/out"
  [[ $(ls out/drawn/*.npz | wc -l) -eq 128 ]] || fail "not 128 motions: $(ls out/drawn)"
  for gait in walk run; do
    jq -e '.motions | length == 64' "out/drawn-${gait}s.json" >/dev/null || fail "not 64 $gait motions"
    jq -e '.all.style_recognition.total == 64 and .all.content_recognition.total == 64' \
      "out/drawn-${gait}s.json" >/dev/null || fail "the $gait report has no recognition"
  done
  jq -c '.all | {motions, style_recognition, content_recognition}' out/drawn-walks.json out/drawn-runs.json >&3
  jq -e '.all.content_recognition.right >= 58' out/drawn-walks.json >/dev/null ||
    fail "fewer than 58 of the 64 walks recognised as walks"
}

# The bones of the drawn walks and runs against the Xia actor's (every Xia clip has the same
# skeleton): within 5%, as the README says.
@test "real data: the drawn walks and runs keep the Xia actor's bone lengths within 5%" {
  need_xia
  need_jq
  run -0 make -s -C "$E2E_DIR/../../examples" drawn-paths BIN="$SVR_BIN" OUT="$T/out" DRAWN_STYLES="old proud"
  "$SVR_BIN/bvh-import" -q "$XIA/neutral_01_000.bvh" -o actor.json
  for gait in walk run; do
    "$SVR_BIN/motion-eval" -q --no-classifiers --reference actor.json --json "bones_$gait.json" out/drawn/*-"$gait"-*.npz
    jq -c --arg gait "$gait" '{gait: $gait, bones: .all.bone_deviation_percent}' "bones_$gait.json" >&3
    jq -e '.all.bone_deviation_percent < 5' "bones_$gait.json" >/dev/null ||
      fail "the drawn ${gait}s' bones are $(jq '.all.bone_deviation_percent' "bones_$gait.json")% off the actor's"
  done
}

# The issue's whole chain on real data: a generated walk and an imported Xia walk through
# retarget | footfix | export-gltf give GLB files that the Khronos validator passes and
# three.js plays with the motion's duration and the avatar's joints, with the feet
# sliding no more than in the real Xia walks of that style.
@test "real data: generated and imported walks become GLB files that validate, play and keep their feet planted" {
  need_xia
  need_clients
  "$SVR_BIN/traj-draw-import" -q "$PATHS/figure-eight.svg" | "$SVR_BIN/velocity-design" -q --style old --gait walk |
    "$SVR_BIN/flow-sample" -q --seed 1 | "$SVR_BIN/retarget" -q | "$SVR_BIN/footfix" -q --detect -o generated.json
  for clip in old_01_000 old_01_001 old_01_002; do
    "$SVR_BIN/bvh-import" -q "$XIA/$clip.bvh" | "$SVR_BIN/retarget" -q | "$SVR_BIN/footfix" -q --detect -o "$clip.json"
  done
  real=$(jq -s '[.[].metadata.footfix.sliding_before_m_per_s] | add / length * 100' old_01_00?.json)
  generated=$(jq '.metadata.footfix.sliding_after_m_per_s * 100' generated.json)
  runs=$(jq '.metadata.footfix.contact_runs' generated.json)
  printf '# foot sliding: generated old walk after footfix %s cm/s (%s contact runs), real old walks %s cm/s\n' \
    "$generated" "$runs" "$real" >&3
  awk -v g="$generated" -v r="$real" 'BEGIN { exit !(g <= r) }' || fail "generated $generated cm/s, real $real cm/s"
  "$SVR_BIN/export-gltf" -q generated.json -o generated.glb
  "$SVR_BIN/export-gltf" -q old_01_000.json -o imported.glb
  run -0 gltf_validate generated.glb imported.glb
  shots=$(artefact_dir pipeline)
  for name in generated:generated.json imported:old_01_000.json; do
    glb=${name%%:*}.glb stream=${name#*:}
    frames=$(jq '.positions | length' "$stream")
    run -0 gltf_play "$glb" "$shots/${name%%:*}.png"
    jq -e --argjson frames "$frames" '.joints == 27 and .skinned_meshes == 1 and
      (.animations | length) == 1 and .animations[0].frames == $frames and
      ((.animations[0].duration - ($frames - 1) / 30) | fabs) < 1e-3' <<<"$output" ||
      fail "three.js played $glb as: $output"
  done
}
