// Velocity design (paper Sec. III-C, stylized generation): a drawn path, untimed, becomes
// the per-frame root trajectory, displacements and labels that the model is driven by,
// with speeds, speed changes and turning slow-downs measured from the data
// (kinematics/speed_dictionary.h). Pure maths: no I/O. Conventions: core/conventions.h.
//
// The path: rows (x, z, yaw) at points along it (metres, radians), the heading yaw being
// the path's tangent. Consecutive points closer than kCoincidentDistance (1 micrometre,
// kinematics/path.h) are merged, the first kept. Positions are interpolated linearly
// along the arc length s, and so is the heading, unwrapped (each step the shorter way
// round), so that a turn of the path is a turn of the character spread over the step in
// which it happens.
//
// The plan: gait states in order, each for a distance, a duration, or the rest of the
// path. walk and run move along the path at their (style, walk|run) speed; idle stands
// still at the point where the previous segment ended, for its duration, with zero
// displacement and the content label walk (the Xia data has no idle content, and walk
// with no displacement is the nearest the model knows). Rules:
//   - the motion starts and ends at rest;
//   - a moving segment's amount is its distance along the path (m) or its duration (s,
//     from entering it to leaving it, its own speed changes included);
//   - the last walk or run segment continues to the path's end when the plan's amounts
//     fall short of it (it alone may be given as the rest of the path); a plan longer than
//     the path (by more than VelocityOptions::tolerance) is an error naming both lengths.
//
// Speed along the path: the lowest of
//   - the segment's speed (the dictionary's typical speed of its (style, content), or one
//     drawn within its spread, times a scale),
//   - the turning bounds of the segment's (style, content): at curvature k = |dyaw/ds| the
//     lateral acceleration v^2 k stays under the measured lateral_acceleration and the
//     turning rate v k under the measured turning_rate, so a sharp corner is walked slowly
//     and a bend of any sharpness takes at least |angle| / turning_rate seconds,
//   - 0 at the start, at the end and at every idle segment,
// then limited by the acceleration: speed changes at the constant rate of the measured
// acceleration of the segment in which they happen, which is the faster of two
// neighbouring segments: a faster segment speeds up after its start and slows down before
// its end, so that a slower segment, a stop or a corner is reached at its own speed. The
// speed is continuous and changes by at most acceleration / fps from frame to frame.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/conventions.h"
#include "core/motion.h"
#include "kinematics/root_frame.h"
#include "kinematics/speed_dictionary.h"

namespace svr {

enum class Gait { idle, walk, run };

// "idle", "walk", "run".
std::string_view gait_name(Gait gait);
std::optional<Gait> gait_from_name(std::string_view name);
// The content label of a gait's frames: walk for idle (see above).
std::string_view gait_content(Gait gait);

struct PlanSegment {
  enum class Extent { distance, duration, rest };
  Gait gait = Gait::walk;
  std::string style;  // empty: VelocityOptions::style
  Extent extent = Extent::rest;
  double amount = 0.0;  // metres (distance) or seconds (duration); unused for rest

  bool operator==(const PlanSegment&) const = default;
};

using VelocityPlan = std::vector<PlanSegment>;

// What is wrong with a plan's structure, or "" when nothing is: no segments, an amount
// that is not a positive finite number, an idle segment without a duration, 'rest' on a
// segment other than the last walk or run one, no walk or run segment at all. The plan
// readers (formats/plan.h) throw it in their own error type.
std::string plan_problem(const VelocityPlan& plan);

struct VelocityOptions {
  std::string style = "neutral";  // of the segments that name none
  double fps = kModelFps;
  double speed_scale = 1.0;       // times every segment's speed (not the bounds)
  // 0: each segment moves at its typical speed. Otherwise each walk or run segment draws
  // its speed as typical + speed_variation * spread * N(0, 1), kept within the measured
  // clips' smallest and largest mean speeds; the draw of segment k depends on (seed, k).
  double speed_variation = 0.0;
  std::uint64_t seed = 0;
  double tolerance = 0.01;        // m by which the plan's distances may exceed the path
};

// One plan segment as timed.
struct TimedSegment {
  PlanSegment plan;              // as given
  std::string style;             // resolved
  std::string content;           // the frames' content label
  double speed = 0.0;            // planned speed, m/s (0 for idle)
  double start = 0.0, end = 0.0;            // arc length along the path, m
  double start_time = 0.0, end_time = 0.0;  // s from the first frame
};

struct VelocityDesign {
  double fps = 0.0;
  Poses root;               // frames x 3: (x, z, yaw) on the path
  Poses displacements;      // frames x 3: displacements_from_root(root); d_0 = 0
  Eigen::VectorXd distance; // frames: arc length reached, m
  LabelTrack style;
  LabelTrack content;
  std::vector<TimedSegment> segments;  // one per plan segment, in order
  double length = 0.0;      // of the path, m
  double duration = 0.0;    // s; the last frame is at min(k / fps, duration)
  // The last walk or run segment was given a distance or a duration and went on to the
  // path's end beyond it.
  bool extended = false;

  int num_frames() const { return static_cast<int>(root.rows()); }
};

// Throws InputError when a segment's style (or options.style, for those that name none)
// is not among the dictionary's styles, listing them, or when the dictionary has no entry
// for a walk or run segment's (style, content). design_velocity() checks it too.
void check_plan_styles(const VelocityPlan& plan, const SpeedDictionary& dictionary,
                       const VelocityOptions& options = {});

// Times the path. Throws InputError for a path with fewer than 2 distinct points, a
// non-finite value, a plan with a problem (plan_problem), a style the dictionary does not
// have (listing its styles) or a (style, walk|run) pair it has no entry for, and a plan
// that does not fit the path (naming the lengths or the segment that does not fit).
VelocityDesign design_velocity(const Poses& path, const VelocityPlan& plan, const SpeedDictionary& dictionary,
                               const VelocityOptions& options = {});

// A run's pace: at least this share of the way from its style's walking speed to its
// running speed. flow-sample tells a run its whole content strength there
// (synthesis/label_strengths.h); below it a generated run passes for a walk more often.
inline constexpr double kRunPaceShare = 0.5;

// The share of a run segment's frames at a run's pace (kRunPaceShare, between the
// dictionary's typical speeds of its style's walk and run). Bends, starts and stops hold a
// run on a small path below it. NAN for a segment that is not a run, or whose style has no
// walk entry.
double run_pace_share(const VelocityDesign& design, const TimedSegment& segment, const SpeedDictionary& dictionary);

// The path of a path stream (traj-draw-import): its root rows. Throws InputError when the
// stream has no root, has fps (it is already timed) or has another per-frame field.
Poses path_from_stream(const Motion& stream);

// The control stream flow-sample reads: fps, root, displacements, style and content
// labels, and `metadata` as it is.
Motion to_control_stream(const VelocityDesign& design, const nlohmann::ordered_json& metadata);

// What was done, for the stream's metadata: fps, length, duration, frames, and per
// segment its state, style, content, speed, start and end (m) and start_time and
// end_time (s).
nlohmann::ordered_json describe(const VelocityDesign& design);

}  // namespace svr
