#!/usr/bin/env bats
# traj-draw-import end to end: each input format from examples/paths/ into a path stream
# (root rows only, evenly spaced, no fps), the page-to-floor orientation of SVG drawings,
# the VR log's skipped rays, stdin, NPZ output, and bad input (one error line, exit 1, no
# output file) and bad usage (exit 2).

load helpers

PATHS=$E2E_DIR/../../examples/paths

setup() {
  TOOL=traj-draw-import
  make_work_dir
}

traj() { "$SVR_BIN/traj-draw-import" "$@"; }

# Checks of every path stream $1 (JSON): root rows only, no fps, evenly spaced points, the
# metadata the man page lists; then runs the Python code $2 with `root` (N x 3), `meta` (the
# tool's metadata) and `log` (the further arguments) defined, and expects it to print ok.
check_path_stream() {
  local stream=$1 code=$2
  shift 2
  run -0 py '
s = json.load(open(sys.argv[1]))
assert set(s) == {"format", "version", "root", "metadata"}, sorted(s)
root = np.asarray(s["root"], dtype=float)
meta = s["metadata"]["traj-draw-import"]
for key in ("source", "input_format", "length_m", "raw_points", "spacing_m", "smooth_m"):
    assert key in meta, (key, meta)
steps = np.linalg.norm(np.diff(root[:, :2], axis=0), axis=1)
# Evenly spaced along the path: chords within 3 mm of the arc-length step (a chord is a
# little shorter than its arc at a corner rounded over a few centimetres).
assert np.abs(steps - meta["spacing_m"]).max() < 3e-3, (steps.min(), steps.max(), meta["spacing_m"])
assert abs(meta["spacing_m"] * (len(root) - 1) - meta["length_m"]) < 1e-3
assert (np.abs(root[:, 2]) <= np.pi + 1e-6).all()
# The yaw is the heading of the tangent, atan2(dx, dz): central differences, one-sided at
# the ends of an open path, across the start of a closed one.
p = root[:, :2]
if len(p) >= 4 and np.allclose(p[0], p[-1], atol=1e-6):
    before, after = np.r_[p[-2:-1], p[:-1]], np.r_[p[1:], p[1:2]]
else:
    before, after = np.r_[p[:1], p[:-1]], np.r_[p[1:], p[-1:]]
tangent = after - before
error = np.angle(np.exp(1j * (root[:, 2] - np.arctan2(tangent[:, 0], tangent[:, 1]))))
assert np.abs(error).max() < 1e-3, np.abs(error).max()
log = sys.argv[2:]
'"$code"'
print("ok")' "$stream" "$@"
  assert_output ok
}

# --- each input format -----------------------------------------------------------------

@test "walk.csv (timed t,x,z points with a header): a path stream from its first point to its last" {
  need_numpy
  run -0 --separate-stderr traj "$PATHS/walk.csv" -o walk.json
  [[ ${#stderr_lines[@]} == 2 ]] || fail "expected two log lines, got: $stderr"
  [[ ${stderr_lines[0]} == "traj-draw-import: $PATHS/walk.csv (csv): 32 points, stroke 9.13 m in 7.75 s" ]] ||
    fail "unexpected first log line: ${stderr_lines[0]}"
  [[ ${stderr_lines[1]} == "traj-draw-import: 32 distinct points in, "*" out, every 0.05"*" m along 9.1"*" m smoothed over 0.050 m" ]] ||
    fail "unexpected second log line: ${stderr_lines[1]}"
  check_path_stream walk.json '
assert meta["input_format"] == "csv" and meta["raw_points"] == 32 and meta["duration_s"] == 7.75, meta
assert "skipped_rays" not in meta
assert meta["source"].endswith("examples/paths/walk.csv")
assert 9.0 < meta["length_m"] < 9.2 and abs(meta["spacing_m"] - 0.05) < 0.001, meta
assert np.allclose(root[0, :2], [0, 0], atol=1e-6) and np.allclose(root[-1, :2], [2.85, 7.85], atol=1e-6)
assert abs(root[0, 2]) < 0.1, root[0]   # it sets off along +z: heading 0'
}

@test "square.json: a closed 2.5 m square, corners rounded by the smoothing, headings around it" {
  need_numpy
  run -0 --separate-stderr traj "$PATHS/square.json" -o square.json
  [[ $stderr == *"5 points, stroke 10.00 m"* && $stderr == *", closed" ]] || fail "unexpected log: $stderr"
  check_path_stream square.json '
assert meta["input_format"] == "json" and meta["raw_points"] == 5 and "duration_s" not in meta, meta
assert 9.8 < meta["length_m"] < 10.0, meta
assert np.allclose(root[0], root[-1], atol=1e-6), (root[0], root[-1])
# Halfway along each side: +x, +z, -x, -z, headings pi/2, 0, -pi/2, pi.
for k, (x, z, yaw) in enumerate([(1.25, 0, np.pi / 2), (2.5, 1.25, 0), (1.25, 2.5, -np.pi / 2), (0, 1.25, np.pi)]):
    i = np.argmin(np.hypot(root[:, 0] - x, root[:, 1] - z))
    assert np.hypot(root[i, 0] - x, root[i, 1] - z) < 0.03, (k, root[i])
    assert abs(np.angle(np.exp(1j * (root[i, 2] - yaw)))) < 1e-3, (k, root[i])'
  # No smoothing and a 0.25 m step: the square exactly, 40 steps.
  run -0 traj -q --smooth 0 --spacing 0.25 "$PATHS/square.json" -o exact.json
  check_path_stream exact.json '
assert len(root) == 41 and meta["spacing_m"] == 0.25 and meta["length_m"] == 10 and meta["smooth_m"] == 0, meta
assert np.allclose(root[10, :2], [2.5, 0]) and np.allclose(root[20, :2], [2.5, 2.5])'
}

@test "figure-eight.svg (curves, a layer transform): a self-intersecting loop that turns both ways" {
  need_numpy
  run -0 --separate-stderr traj "$PATHS/figure-eight.svg" -o eight.json
  [[ $stderr == *"(svg): "*", closed" ]] || fail "unexpected log: $stderr"
  check_path_stream eight.json '
assert meta["input_format"] == "svg" and 11.5 < meta["length_m"] < 12.2, meta
# The layer transform centres the crossing on the origin; the loop starts and ends there.
assert np.allclose(root[0, :2], [0, 0], atol=0.01) and np.allclose(root[0], root[-1], atol=1e-6), (root[0], root[-1])
# The lobes are 2.4 m long. On the page the first goes right (page x > 0): on the floor,
# that is -x.
assert -2.45 < root[:, 0].min() < -2.35 and 2.35 < root[:, 0].max() < 2.45, (root[:, 0].min(), root[:, 0].max())
assert root[10 : len(root) // 4, 0].max() < 0, "the first lobe is not at -x on the floor"
# Setting off up the page and to its right: forward (+z) and to the right (-x), yaw in (-pi/2, 0).
assert -np.pi / 2 < root[0, 2] < 0, root[0]
# A lobe to the right (clockwise seen from above, the yaw falls) then one to the left:
# the turns cancel. Each lobe turns by 2 pi less the 67 degrees between the two directions
# through the crossing (up the page and 34 degrees to the right, then to the left).
turns = np.angle(np.exp(1j * np.diff(root[:, 2])))
assert abs(turns.sum()) < 0.05, turns.sum()
half = len(root) // 2
assert turns[:half].sum() < -4.5 and turns[half:].sum() > 4.5, (turns[:half].sum(), turns[half:].sum())'
}

@test "controller.vrlog: rays meet the floor; those above the horizon are skipped and counted" {
  need_numpy
  run -0 --separate-stderr traj "$PATHS/controller.vrlog" -o vr.json
  # The rays pointing above the horizon, counted from the log itself.
  local above
  above=$(py 'print(sum(1 for line in open(sys.argv[1]) if line.strip() and json.loads(line)["direction"][1] >= 0))' \
    "$PATHS/controller.vrlog")
  [[ $above -ge 3 ]] || fail "the example log has only $above rays above the horizon"
  local samples
  samples=$(grep -c . "$PATHS/controller.vrlog")
  [[ $stderr == *"(vr): $((samples - above)) points, "*" in "*" s; $above of $samples rays skipped ($above not pointing down, 0 beyond 20.0 m)"* ]] ||
    fail "unexpected log: $stderr"
  [[ $stderr == *"smoothed over 0.200 m"* ]] || fail "VR logs are not smoothed over 0.2 m by default: $stderr"
  check_path_stream vr.json '
assert meta["input_format"] == "vr" and meta["skipped_rays"] == int(log[0]), (meta, log)
assert meta["raw_points"] == int(log[1]) - int(log[0]) and 7.9 < meta["duration_s"] < 8.1, meta
# The S curve drawn 1 to 6 m ahead of the user, 7.2 m long.
assert 6.9 < meta["length_m"] < 7.4, meta
assert 0.9 < root[:, 1].min() and root[:, 1].max() < 6.1 and np.abs(root[:, 0]).max() < 1.4
# Smoothed: no step turns by more than 0.3 rad.
assert np.abs(np.angle(np.exp(1j * np.diff(root[:, 2])))).max() < 0.3' "$above" "$samples"
}

@test "the VR log, regenerated by its committed script, is the committed one" {
  run -0 "$PY" "$PATHS/make_controller_log.py" regenerated.vrlog
  run -0 cmp regenerated.vrlog "$PATHS/controller.vrlog"
}

# --- orientation -----------------------------------------------------------------------

@test "an L drawn down the page then to its right is a left turn on the floor (+z up the page, +x to its left)" {
  need_numpy
  printf '<svg xmlns="http://www.w3.org/2000/svg">\n<path d="M 0 0 V 200 H 100"/>\n</svg>\n' >L.svg
  run -0 traj -q --smooth 0 --spacing 0.1 L.svg -o L.json
  check_path_stream L.json '
# Page (x, y) -> floor (x, z) = -0.01 (x, y): down the page is -z, its right is -x.
assert np.allclose(root[0, :2], [0, 0]) and np.allclose(root[20, :2], [0, -2]) and np.allclose(root[-1, :2], [-1, -2]), root
assert np.allclose(root[0, 2], np.pi) and np.allclose(root[-1, 2], -np.pi / 2), (root[0], root[-1])
# Turning left is counter-clockwise seen from above: the yaw grows by pi/2.
assert np.isclose(np.angle(np.exp(1j * (root[-1, 2] - root[0, 2]))), np.pi / 2)'
  # The same L with --scale 1 (a user unit is a metre) is 100 times larger.
  run -0 traj -q --smooth 0 --spacing 10 --scale 1 L.svg -o big.json
  check_path_stream big.json 'assert np.allclose(root[-1, :2], [-100, -200]), root[-1]'
}

# --- inputs and outputs ----------------------------------------------------------------

@test "standard input, --input-format, NPZ output and -q" {
  need_numpy
  run -0 --separate-stderr traj -q -o from-stdin.json <"$PATHS/walk.csv"
  assert_no_stderr
  check_path_stream from-stdin.json 'assert meta["source"] == "stdin"'
  traj -q "$PATHS/walk.csv" | sed 's|"source":"[^"]*"|"source":"stdin"|' | cmp - from-stdin.json
  # A CSV named otherwise, the format given.
  cp "$PATHS/walk.csv" walk.txt
  run -0 traj -q --input-format csv walk.txt -o forced.json
  # NPZ: root (N, 3) float32, no fps.
  run -0 traj -q "$PATHS/square.json" -o square.npz
  run -0 py '
m = np.load(sys.argv[1])
assert m["root"].shape[1] == 3 and m["root"].dtype == np.float32, m["root"].shape
assert "fps" not in m.files and "positions" not in m.files, m.files
assert json.loads(str(m["metadata"]))["traj-draw-import"]["input_format"] == "json"
print("ok")' square.npz
  assert_output ok
}

@test "--help lists the tool's options, --version names it" {
  run -0 traj --help
  local option
  for option in --input-format --scale --smooth --spacing --max-reach -o,--output -q,--quiet; do
    assert_output --partial "$option"
  done
  run -0 traj --version
  assert_output --regexp '^traj-draw-import \(StyleVR toolkit\) [0-9]+\.[0-9]+\.[0-9]+$'
}

# --- bad input: one error line, exit 1, no output file --------------------------------

# Runs the tool on $1 (in $T) with -o out.json; expects exit 1, one error line at $2
# (WHERE) saying the rest, nothing on stdout, and no out.json.
import_fails() {
  local file=$1 where=$2
  shift 2
  run -1 --separate-stderr traj "$file" -o out.json
  assert_output ""
  assert_error_line "$where" "$@"
  assert_no_output_file "$T" out.json
}

@test "no point, one point, only coincident points: exit 1" {
  : >empty.csv
  import_fails empty.csv empty.csv "input is empty"
  printf 'x,z\n' >header.csv
  import_fails header.csv header.csv "no points: the input holds no point"
  printf 'x,z\n1,2\n' >one.csv
  import_fails one.csv one.csv "one point only: a path needs two or more"
  printf 'x,z\n1,2\n1,2\n1,2\n' >same.csv
  import_fails same.csv same.csv "the path has zero length: all 3 points are at (1, 2)"
  printf '[]\n' >none.json
  import_fails none.json none.json "no points"
}

@test "NaN, Inf and unparsable numbers: exit 1, file:line and the value" {
  printf 'x,z\n0,0\nnan,1\n' >nan.csv
  import_fails nan.csv nan.csv:3 "value 'nan' is NaN or Inf (expected a finite number)"
  printf '0 0\n1 -inf\n' >inf.csv
  import_fails inf.csv inf.csv:2 "value '-inf' is NaN or Inf"
  printf 't,x,z\n0,0,0\n0.1,1.5x,0\n' >token.csv
  import_fails token.csv token.csv:3 "value '1.5x' is not a number"
  printf '0,0\n1,1,1\n' >columns.csv
  import_fails columns.csv columns.csv:2 "line has 3 values, expected 2"
  printf '[[0, 0],\n [1, NaN]]\n' >nan.json
  import_fails nan.json nan.json:2 "malformed JSON"
  printf '[[0, 0],\n [1, "a"]]\n' >string.json
  import_fails string.json string.json:2 "point 2 is '[1,\"a\"]'"
  printf 't,x,z\n1,0,0\n0.5,1,1\n' >back.csv
  import_fails back.csv back.csv:3 "time goes back: 0.5 s after 1 s"
}

@test "an SVG without a path, with an unsupported command, or not SVG: exit 1" {
  printf '<svg xmlns="http://www.w3.org/2000/svg">\n<text>a path</text>\n</svg>\n' >nopath.svg
  import_fails nopath.svg nopath.svg "the SVG has no path: no <path>, <polyline>"
  printf '<svg xmlns="http://www.w3.org/2000/svg">\n<defs><path d="M 0 0 L 1 1"/></defs>\n</svg>\n' >defs.svg
  import_fails defs.svg defs.svg "the SVG has no path"
  printf '<svg xmlns="http://www.w3.org/2000/svg">\n<path\n   d="M 0 0 L 10 10\n      R 20 20"/>\n</svg>\n' >command.svg
  import_fails command.svg command.svg:4 "unsupported path command 'R'"
  printf '<svg><path d="M 0 0 L 1 1" transform="spin(30)"/></svg>\n' >transform.svg
  import_fails transform.svg transform.svg:1 "unsupported transform 'spin'"
  printf '<html><body/></html>\n' >page.svg
  import_fails page.svg page.svg:1 "not an SVG document: the root element is <html>"
  printf 'x,z\n0,0\n1,1\n' >points.csv
  run -1 --separate-stderr traj --input-format svg points.csv -o out.json
  assert_error_line points.csv "not an SVG document: no <svg> element"
  assert_no_output_file "$T" out.json
}

@test "VR logs: every ray above the horizon, a controller below the floor, a malformed line: exit 1" {
  local up='{"t": 0, "origin": [0, 1.2, 0], "direction": [0, 0.3, 1]}'
  printf '%s\n%s\n%s\n' "$up" "${up/\"t\": 0/\"t\": 0.0167}" "${up/\"t\": 0/\"t\": 0.0333}" >up.vrlog
  import_fails up.vrlog up.vrlog "0 of the 3 rays meet the floor (3 point up or along it, 0 meet it beyond the reach of 20 m)"
  printf '%s\n%s\n' '{"t": 0, "origin": [0, 1.2, 0], "direction": [0, -1, 1]}' \
    '{"t": 0.0167, "origin": [0, -1.2, 0], "direction": [0, -1, 1]}' >below.vrlog
  import_fails below.vrlog below.vrlog:2 "the controller is below the floor (origin y = -1.2)"
  printf '%s\n%s\n' '{"t": 0, "origin": [0, 1.2, 0], "direction": [0, -1, 1]}' '{"t": 0.0167, "origin": [0, 1.2' >cut.vrlog
  import_fails cut.vrlog cut.vrlog:2 "malformed JSON"
  printf 't,ox,oy,oz,dx,dy,dz\n0,0,1.2,0,0,-1,1\n0.0167,0,1.2,0,0,-1\n' >short.csv
  import_fails short.csv short.csv:3 "line has 6 values, expected 7"
}

@test "a motion stream, a missing file, a directory: exit 1" {
  printf 'x,z\n0,0\n1,1\n' >p.csv
  traj -q p.csv -o stream.json
  import_fails stream.json stream.json "input is a motion stream, not a drawn path"
  import_fails missing.csv missing.csv "cannot open: No such file or directory"
  mkdir folder.csv
  import_fails folder.csv folder.csv "is a directory, expected a file"
}

# --- usage errors (exit 2) -------------------------------------------------------------

@test "bad option values: exit 2, the value quoted" {
  printf 'x,z\n0,0\n1,1\n' >p.csv
  local -a bad=("--spacing 0" "--spacing abc" "--smooth -1" "--scale 0" "--max-reach -5" "--input-format xml"
                "--format xml")
  local args
  for args in "${bad[@]}"; do
    # shellcheck disable=SC2086
    run -2 --separate-stderr traj $args p.csv -o out.json
    assert_output ""
    assert_usage_line "${args%% *}"
    assert_no_output_file "$T" out.json
  done
}
