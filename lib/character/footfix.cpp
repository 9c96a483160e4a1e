#include "character/footfix.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "character/two_bone_ik.h"
#include "core/conventions.h"
#include "core/error.h"
#include "kinematics/low_pass.h"

namespace svr {

namespace sk = skeleton21;
using Eigen::Quaterniond;
using Eigen::Vector3d;

namespace {

struct Leg {
  int hip, knee, ankle, toe;  // 21-joint indices
  int ankle_contact, toe_contact;  // columns of the contact flags (kFootJoints order)
};
constexpr Leg kLegs[2] = {{sk::kLeftUpLeg, sk::kLeftLeg, sk::kLeftFoot, sk::kLeftToeBase, 0, 1},
                          {sk::kRightUpLeg, sk::kRightLeg, sk::kRightFoot, sk::kRightToeBase, 2, 3}};
struct Arm {
  int elbow, wrist, tip;
};
constexpr Arm kArms[2] = {{sk::kLeftForeArm, sk::kLeftHand, sk::kLeftHandIndex1},
                          {sk::kRightForeArm, sk::kRightHand, sk::kRightHandIndex1}};

Vector3d point(const Poses& poses, Eigen::Index t, int k) { return poses.row(t).segment<3>(3 * k).transpose(); }
void set_point(Poses& poses, Eigen::Index t, int k, const Vector3d& p) { poses.row(t).segment<3>(3 * k) = p.transpose(); }

// The binomial window of `size` taps (odd), normalised.
std::vector<double> binomial_window(int size) {
  std::vector<double> weights{1.0};
  for (int n = 1; n < size; ++n) {
    std::vector<double> next(weights.size() + 1, 0.0);
    for (size_t i = 0; i < weights.size(); ++i) next[i] += weights[i], next[i + 1] += weights[i];
    weights = std::move(next);
  }
  double sum = 0.0;
  for (const double w : weights) sum += w;
  for (double& w : weights) w /= sum;
  return weights;
}

// The stream's local transforms of frame t on the rig.
void local_transforms(const Motion& motion, const Rig& rig, Eigen::Index t, JointTransforms& local) {
  local.resize(rig.num_joints());
  for (int j = 0; j < rig.num_joints(); ++j) {
    const auto q = motion.rotations.row(t).segment<4>(4 * j).cast<double>();
    local.rotations[j] = Quaterniond(q(3), q(0), q(1), q(2)).normalized();
    local.translations[j] = j == 0 ? Vector3d(motion.root_translation.row(t).cast<double>().transpose())
                                   : rig.skeleton.offsets[j];
  }
}

void check(const Motion& input, const Rig* rig) {
  if (!(input.fps > 0.0)) throw InputError("the stream has no frame rate", "fps");
  if (rig) {
    rig->validate();
    if (!input.rotations.rows() || !input.root_translation.rows())
      throw InputError("a stream with a skeleton other than the 21 joints needs rotations and a root translation "
                       "(retarget writes them)",
                       "rotations");
    if (input.rotations.cols() != 4 * rig->num_joints())
      throw InputError("rotations are for " + std::to_string(input.rotations.cols() / 4) +
                           " joints; the skeleton has " + std::to_string(rig->num_joints()),
                       "rotations");
  } else if (input.positions.cols() != sk::kPoseSize) {
    throw InputError("footfix needs the positions of the 21-joint skeleton or a retargeted stream; the input has " +
                         std::to_string(input.positions.cols() / 3) + " joints",
                     "positions");
  }
}

// The stream's contacts in kFootJoints order, named by `names[k]`; empty when it lacks any.
FrameFlags stream_contacts(const Motion& motion, const std::array<std::string, 4>& names) {
  if (!motion.contacts) return {};
  FrameFlags flags(motion.num_frames(), 4);
  for (int k = 0; k < 4; ++k) {
    int column = -1;
    for (size_t c = 0; c < motion.contacts->joints.size(); ++c)
      if (motion.contacts->joints[c] == names[k]) column = static_cast<int>(c);
    if (column < 0) return {};
    flags.col(k) = motion.contacts->flags.col(column);
  }
  return flags;
}

// A foot whose ankle or toe is on the floor (within `height` of its standing height, as
// detect_contacts measures it) next to a stance is in that stance: a generated foot skims
// the floor as it lands and lifts, still moving. Each stance grows, frame by frame, over
// the frames next to it in which one of its joints is on the floor; those joints stand.
void grow_stances(FrameFlags& flags, const Poses& points, double fps, double height) {
  const FrameFlags low =
      detect_contacts(points, fps, ContactOptions{.max_speed = std::numeric_limits<double>::infinity(),
                                                  .max_height = height});
  const Eigen::Index frames = flags.rows();
  for (const Leg& leg : kLegs) {
    const int ankle = leg.ankle_contact, toe = leg.toe_contact;
    const auto planted = [&](Eigen::Index t) { return flags(t, ankle) || flags(t, toe); };
    const auto on_floor = [&](Eigen::Index t) { return low(t, ankle) || low(t, toe); };
    FrameFlags grown = flags;
    const auto stand = [&](Eigen::Index u) {
      grown(u, ankle) = low(u, ankle);
      grown(u, toe) = low(u, toe);
    };
    for (Eigen::Index t = 0; t < frames; ++t) {
      if (!planted(t)) continue;
      for (Eigen::Index u = t - 1; u >= 0 && !planted(u) && on_floor(u); --u) stand(u);
      for (Eigen::Index u = t + 1; u < frames && !planted(u) && on_floor(u); ++u) stand(u);
    }
    flags.col(ankle) = grown.col(ankle);
    flags.col(toe) = grown.col(toe);
  }
}

// Per frame, how far each leg's foot moves (frames x 6: left, right). Inside a stance
// (frames in which the foot's ankle or toe is in contact) it moves by minus the planted
// joint's drift since the stance began (the ankle while it stands, else the toe), plus that
// drift's mean over the stance, so that the planted joint stays on one place and the foot
// pivots on it. The foot keeps the stream's orientation: a flat foot that the stream turns
// turns about its ankle. Just outside a stance, its correction at that end fades out, so
// that the swing keeps its own motion.
Poses foot_corrections(const Poses& points, const FrameFlags& flags, int blend_frames, int& stances) {
  const Eigen::Index frames = points.rows();
  Poses corrections = Poses::Zero(frames, 6);
  for (int side = 0; side < 2; ++side) {
    const Leg& leg = kLegs[side];
    auto correction = corrections.middleCols<3>(3 * side);
    const auto stands = [&](Eigen::Index t, int column) { return flags(t, column) != 0; };
    const auto planted = [&](Eigen::Index t) { return stands(t, leg.ankle_contact) || stands(t, leg.toe_contact); };
    std::vector<bool> inside(frames, false);
    for (Eigen::Index start = 0; start < frames;) {
      if (!planted(start)) { ++start; continue; }
      Eigen::Index end = start + 1;
      while (end < frames && planted(end)) ++end;
      ++stances;
      Vector3d drift = Vector3d::Zero(), mean = Vector3d::Zero();
      for (Eigen::Index t = start; t < end; ++t) {
        if (t > start) {
          const int joint = stands(t, leg.ankle_contact) && stands(t - 1, leg.ankle_contact) ? leg.ankle : leg.toe;
          drift += point(points, t, joint) - point(points, t - 1, joint);
        }
        correction.row(t) = -drift.transpose();
        mean += drift / static_cast<double>(end - start);
        inside[t] = true;
      }
      for (Eigen::Index t = start; t < end; ++t) correction.row(t) += mean.transpose();
      const Eigen::RowVector3d at_start = correction.row(start), at_end = correction.row(end - 1);
      for (Eigen::Index d = 1; d <= blend_frames; ++d) {
        const double weight = 0.5 * (1.0 + std::cos(kPi * static_cast<double>(d) / (blend_frames + 1)));
        if (start - d >= 0 && !inside[start - d]) correction.row(start - d) += weight * at_start;
        if (end - 1 + d < frames && !planted(end - 1 + d)) correction.row(end - 1 + d) += weight * at_end;
      }
      start = end;
    }
  }
  return corrections;
}

// Where a leg's knee, ankle and toe go at frame t for its targets.
struct LegSolution {
  Vector3d knee, ankle, toe;
  bool reached;
  double miss;  // m, from the ankle to its place
  Vector3d place, ankle_target, toe_target;  // where the ankle was put, and the foot's places
};
// How far toward the toes a knee's bending direction leans at most (m, added to its offset
// from the hip-ankle line; as far as the ankle is moved, up to this): enough to decide the
// side of a nearly straight leg, and nothing where the leg is left as it is.
constexpr double kKneeLean = 0.01;

// The solution with its knee moved toward `knee` (kept at the thigh's length from the hip),
// the shin and the foot turned toward their places from it.
LegSolution with_knee(const Poses& points, Eigen::Index t, const Leg& leg, LegSolution solution, const Vector3d& knee) {
  const Vector3d hip = point(points, t, leg.hip);
  const double thigh = (point(points, t, leg.knee) - hip).norm();
  const double shin = (point(points, t, leg.ankle) - point(points, t, leg.knee)).norm();
  const double foot = (point(points, t, leg.toe) - point(points, t, leg.ankle)).norm();
  solution.knee = hip + thigh * (knee - hip).normalized();
  solution.ankle = solution.knee + shin * (solution.place - solution.knee).normalized();
  solution.miss = (solution.ankle - solution.ankle_target).norm();
  solution.toe = solution.ankle + foot * (solution.toe_target - solution.ankle).normalized();
  return solution;
}

// The leg solved for the foot's places. Soft inverse kinematics, so that the leg does not
// snap straight: past reach - soft (m) a distance d from the hip is eased to
// e(d) = reach - soft + soft (1 - exp((reach - soft - d) / soft)), and the ankle's place is
// put at e(its distance) - e(the stream's ankle's distance) + the stream's ankle's distance,
// so that where nothing is corrected nothing moves. The knee bends across the hip-ankle
// line as the stream bends it, leaning toward the toes, so that a nearly straight leg does
// not flip its knee back.
LegSolution solve_leg(const Poses& points, Eigen::Index t, const Leg& leg, const Vector3d& ankle_target,
                      const Vector3d& toe_target, double soft) {
  const Vector3d hip = point(points, t, leg.hip), knee = point(points, t, leg.knee);
  const Vector3d ankle = point(points, t, leg.ankle), toe = point(points, t, leg.toe);
  const double reach = (knee - hip).norm() + (ankle - knee).norm();
  const auto eased = [&](double d) {
    return soft > 0.0 && d > reach - soft ? reach - soft + soft * (1.0 - std::exp((reach - soft - d) / soft)) : d;
  };
  const double distance = (ankle_target - hip).norm(), own = (ankle - hip).norm();
  const Vector3d place = distance > 0.0 ? Vector3d(hip + (ankle_target - hip) / distance *
                                                             (eased(distance) - eased(own) + own))
                                        : ankle_target;
  const Vector3d line = (ankle - hip).normalized();
  Vector3d forward = toe - ankle;
  forward.y() = 0.0;
  const double lean = forward.norm() > 1e-9 ? std::min((ankle_target - ankle).norm(), kKneeLean) : 0.0;
  const Vector3d bend = (knee - hip) - (knee - hip).dot(line) * line + lean * forward.normalized();
  LegSolution solution;
  solution.place = place;
  solution.ankle_target = ankle_target;
  solution.toe_target = toe_target;
  solution.knee = two_bone_ik(hip, knee, ankle, place, &solution.reached, &bend);
  return with_knee(points, t, leg, solution, solution.knee);
}

std::vector<bool> subtree(const std::vector<int>& parents, int top) {
  std::vector<bool> inside(parents.size(), false);
  for (size_t j = 0; j < parents.size(); ++j)
    inside[j] = static_cast<int>(j) == top || (parents[j] >= 0 && inside[parents[j]]);
  return inside;
}

void turn_subtree(JointTransforms& world, const std::vector<bool>& inside, const Vector3d& pivot,
                  const Quaterniond& turn) {
  for (int j = 0; j < world.num_joints(); ++j) {
    if (!inside[j]) continue;
    world.rotations[j] = (turn * world.rotations[j]).normalized();
    world.translations[j] = pivot + turn * (world.translations[j] - pivot);
  }
}

// Quaternion average of a window (signs aligned to the middle one).
Quaterniond window_average(const std::vector<Quaterniond>& track, Eigen::Index t, const std::vector<double>& weights) {
  const Eigen::Index half = static_cast<Eigen::Index>(weights.size() / 2), last = static_cast<Eigen::Index>(track.size()) - 1;
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  for (Eigen::Index i = -half; i <= half; ++i) {
    const Quaterniond& q = track[std::clamp<Eigen::Index>(t + i, 0, last)];
    sum += weights[i + half] * (q.dot(track[t]) < 0 ? -1.0 : 1.0) * q.coeffs();
  }
  Quaterniond average;
  average.coeffs() = sum.normalized();
  return average;
}

}  // namespace

Motion footfix(const Motion& input, const Rig* rig, const FootfixOptions& options, FootfixReport& report) {
  check(input, rig);
  report = FootfixReport{};
  const Eigen::Index frames = input.num_frames();
  const int joints = rig ? rig->num_joints() : sk::kNumJoints;

  // The 21 points per frame, and on a rig its world transforms.
  Poses points(frames, sk::kPoseSize);
  std::vector<JointTransforms> worlds(rig ? frames : 0);
  JointTransforms local;
  for (Eigen::Index t = 0; t < frames; ++t) {
    if (!rig) {
      points.row(t) = input.positions.row(t).cast<double>();
      continue;
    }
    local_transforms(input, *rig, t, local);
    forward_kinematics(rig->skeleton.parents, local, worlds[t]);
    const auto placed = rig->points_world(worlds[t]);
    for (int k = 0; k < sk::kNumJoints; ++k) points.row(t).segment<3>(3 * k) = placed.row(k);
  }

  std::array<std::string, 4> names;
  for (int k = 0; k < 4; ++k)
    names[k] = rig ? rig->skeleton.joint_names[rig->points[sk::kFootJoints[k]].joint]
                   : std::string(sk::kJointNames[sk::kFootJoints[k]]);
  FrameFlags flags = options.detect ? FrameFlags() : stream_contacts(input, names);
  report.detected = flags.rows() == 0;
  if (report.detected) flags = detect_contacts(points, input.fps, options.contacts);
  if (options.floor_height > 0) grow_stances(flags, points, input.fps, options.floor_height);
  report.sliding_before = foot_sliding(points, flags, input.fps, &report.contact_pairs);

  const Poses corrections = foot_corrections(points, flags, options.blend_frames, report.contact_runs);
  Poses fixed = points;
  std::vector<bool> hip_tree[2], knee_tree[2], ankle_tree[2];
  if (rig)
    for (int side = 0; side < 2; ++side) {
      hip_tree[side] = subtree(rig->skeleton.parents, rig->points[kLegs[side].hip].joint);
      knee_tree[side] = subtree(rig->skeleton.parents, rig->points[kLegs[side].knee].joint);
      ankle_tree[side] = subtree(rig->skeleton.parents, rig->points[kLegs[side].ankle].joint);
    }
  std::vector<std::array<LegSolution, 2>> solutions(static_cast<size_t>(frames));
  Poses knee_moves = Poses::Zero(frames, 6);
  for (Eigen::Index t = 0; t < frames; ++t)
    for (int side = 0; side < 2; ++side) {
      const Leg& leg = kLegs[side];
      const Vector3d correction = corrections.row(t).segment<3>(3 * side).transpose();
      LegSolution& solution = solutions[size_t(t)][size_t(side)];
      solution = solve_leg(points, t, leg, point(points, t, leg.ankle) + correction,
                           point(points, t, leg.toe) + correction, options.soft_reach);
      knee_moves.row(t).segment<3>(3 * side) = (solution.knee - point(points, t, leg.knee)).transpose();
    }
  // The knees' moves low-passed: near a straight leg, the knee's place is ill-conditioned
  // (a millimetre more from hip to ankle moves it by a centimetre), and a pinned ankle
  // makes the stream's small moves of the hip shake the knee.
  if (options.knee_smoothing_hz > 0 && options.knee_smoothing_hz < input.fps / 2) {
    knee_moves = low_pass(knee_moves, options.knee_smoothing_hz, input.fps);
    for (Eigen::Index t = 0; t < frames; ++t)
      for (int side = 0; side < 2; ++side) {
        const Leg& leg = kLegs[side];
        LegSolution& solution = solutions[size_t(t)][size_t(side)];
        solution = with_knee(points, t, leg, solution,
                             point(points, t, leg.knee) + knee_moves.row(t).segment<3>(3 * side).transpose());
      }
  }
  for (Eigen::Index t = 0; t < frames; ++t) {
    bool all_reached = true;
    for (int side = 0; side < 2; ++side) {
      const Leg& leg = kLegs[side];
      const LegSolution& solution = solutions[size_t(t)][size_t(side)];
      all_reached = all_reached && solution.reached;
      report.largest_miss = std::max(report.largest_miss, solution.miss);
      if (!rig) {
        set_point(fixed, t, leg.knee, solution.knee);
        set_point(fixed, t, leg.ankle, solution.ankle);
        set_point(fixed, t, leg.toe, solution.toe);
        continue;
      }
      JointTransforms& world = worlds[t];
      const Vector3d hip = point(points, t, leg.hip), knee = point(points, t, leg.knee);
      const Vector3d ankle = point(points, t, leg.ankle), toe = point(points, t, leg.toe);
      const Quaterniond ankle_rotation = world.rotations[rig->points[leg.ankle].joint];
      const Quaterniond thigh_turn = Quaterniond().setFromTwoVectors(knee - hip, solution.knee - hip);
      turn_subtree(world, hip_tree[side], hip, thigh_turn);
      const Vector3d carried_ankle = hip + thigh_turn * (ankle - hip);
      turn_subtree(world, knee_tree[side], solution.knee,
                   Quaterniond().setFromTwoVectors(carried_ankle - solution.knee, solution.ankle - solution.knee));
      // The foot keeps its orientation, turned only as far as the toe's target needs.
      const Quaterniond foot_rotation =
          Quaterniond().setFromTwoVectors(toe - ankle, solution.toe - solution.ankle) * ankle_rotation;
      const int ankle_joint = rig->points[leg.ankle].joint;
      turn_subtree(world, ankle_tree[side], world.translations[ankle_joint],
                   foot_rotation * world.rotations[ankle_joint].conjugate());
    }
    report.unreachable_frames += !all_reached;
  }

  Motion out = input;
  out.contacts = Contacts{std::vector<std::string>(names.begin(), names.end()), flags};
  const std::vector<double> window = binomial_window(std::max(options.hand_window, 1));
  if (!rig) {
    Poses smoothed = fixed;
    for (Eigen::Index t = 0; t < frames; ++t)
      for (const Arm& arm : kArms) {
        const Eigen::Index half = static_cast<Eigen::Index>(window.size() / 2);
        Vector3d forearm = Vector3d::Zero(), hand = Vector3d::Zero();
        for (Eigen::Index i = -half; i <= half; ++i) {
          const Eigen::Index s = std::clamp<Eigen::Index>(t + i, 0, frames - 1);
          forearm += window[i + half] * (point(fixed, s, arm.wrist) - point(fixed, s, arm.elbow));
          hand += window[i + half] * (point(fixed, s, arm.tip) - point(fixed, s, arm.wrist));
        }
        const Vector3d elbow = point(fixed, t, arm.elbow);
        const Vector3d wrist = elbow + (point(fixed, t, arm.wrist) - elbow).norm() * forearm.normalized();
        set_point(smoothed, t, arm.wrist, wrist);
        set_point(smoothed, t, arm.tip, wrist + (point(fixed, t, arm.tip) - point(fixed, t, arm.wrist)).norm() * hand.normalized());
      }
    out.positions = smoothed.cast<float>();
    report.sliding_after = foot_sliding(smoothed, flags, input.fps);
    return out;
  }

  // Back to local rotations, the hands filtered, and the positions by forward kinematics.
  std::vector<std::vector<Quaterniond>> tracks(joints, std::vector<Quaterniond>(frames));
  for (Eigen::Index t = 0; t < frames; ++t)
    for (int j = 0; j < joints; ++j) {
      const int parent = rig->skeleton.parents[j];
      tracks[j][t] = parent < 0 ? worlds[t].rotations[j]
                                : (worlds[t].rotations[parent].conjugate() * worlds[t].rotations[j]).normalized();
    }
  for (const Arm& arm : kArms)
    for (const int k : {arm.elbow, arm.wrist}) {
      std::vector<Quaterniond>& track = tracks[rig->points[k].joint];
      std::vector<Quaterniond> smoothed(frames);
      for (Eigen::Index t = 0; t < frames; ++t) smoothed[t] = window_average(track, t, window);
      track = std::move(smoothed);
    }
  out.positions.resize(frames, 3 * joints);
  Poses after(frames, sk::kPoseSize);
  JointTransforms world;
  for (Eigen::Index t = 0; t < frames; ++t) {
    local_transforms(input, *rig, t, local);
    for (int j = 0; j < joints; ++j) {
      local.rotations[j] = tracks[j][t];
      out.rotations.row(t).segment<4>(4 * j) = tracks[j][t].coeffs().cast<float>();
    }
    forward_kinematics(rig->skeleton.parents, local, world);
    for (int j = 0; j < joints; ++j) out.positions.row(t).segment<3>(3 * j) = world.translations[j].cast<float>();
    const auto placed = rig->points_world(world);
    for (int k = 0; k < sk::kNumJoints; ++k) after.row(t).segment<3>(3 * k) = placed.row(k);
  }
  report.sliding_after = foot_sliding(after, flags, input.fps);
  return out;
}

}  // namespace svr
