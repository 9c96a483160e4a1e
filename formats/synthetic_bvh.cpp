#include "formats/synthetic_bvh.h"

#include <cmath>
#include <filesystem>

#include "core/conventions.h"

namespace svr {

namespace {

constexpr double kMetresPerUnit = 0.0254 / 0.45;

struct JointSpec {
  const char* name;
  int parent;
  double x, y, z;
};

// CMU joint names and order; offsets in CMU units, T-pose, facing +z, left = +x.
constexpr JointSpec kJoints[] = {
    {"Hips", -1, 0, 0, 0},           {"LHipJoint", 0, 0, 0, 0},
    {"LeftUpLeg", 1, 1.5, -1.7, 0},  {"LeftLeg", 2, 0, -7.0, 0},
    {"LeftFoot", 3, 0, -7.0, 0},     {"LeftToeBase", 4, 0, -0.45, 2.3},
    {"RHipJoint", 0, 0, 0, 0},       {"RightUpLeg", 6, -1.5, -1.7, 0},
    {"RightLeg", 7, 0, -7.0, 0},     {"RightFoot", 8, 0, -7.0, 0},
    {"RightToeBase", 9, 0, -0.45, 2.3}, {"LowerBack", 0, 0, 0.5, 0},
    {"Spine", 11, 0, 2.0, 0},        {"Spine1", 12, 0, 2.0, 0},
    {"Neck", 13, 0, 0, 0},           {"Neck1", 14, 0, 1.6, 0},
    {"Head", 15, 0, 1.6, 0},         {"LeftShoulder", 13, 0, 0, 0},
    {"LeftArm", 17, 3.0, 0.4, 0},    {"LeftForeArm", 18, 5.0, 0, 0},
    {"LeftHand", 19, 3.5, 0, 0},     {"LeftFingerBase", 20, 0, 0, 0},
    {"LeftHandIndex1", 21, 0.7, 0, 0}, {"LThumb", 20, 0.5, 0, 0.5},
    {"RightShoulder", 13, 0, 0, 0},  {"RightArm", 24, -3.0, 0.4, 0},
    {"RightForeArm", 25, -5.0, 0, 0}, {"RightHand", 26, -3.5, 0, 0},
    {"RightFingerBase", 27, 0, 0, 0}, {"RightHandIndex1", 28, -0.7, 0, 0},
    {"RThumb", 27, -0.5, 0, 0.5},
};
constexpr int kNumJoints = sizeof kJoints / sizeof kJoints[0];

}  // namespace

BvhFile synthetic_gait(const SyntheticGait& g) {
  BvhFile bvh;
  bvh.frame_time = 1.0 / g.fps;
  for (const JointSpec& spec : kJoints) {
    BvhJoint joint;
    joint.name = spec.name;
    joint.parent = spec.parent;
    joint.offset = {spec.x, spec.y, spec.z};
    if (spec.parent < 0)
      joint.channels = {BvhChannel::x_position, BvhChannel::y_position, BvhChannel::z_position,
                        BvhChannel::z_rotation, BvhChannel::y_rotation, BvhChannel::x_rotation};
    else
      joint.channels = {BvhChannel::z_rotation, BvhChannel::y_rotation, BvhChannel::x_rotation};
    bool has_child = false;
    for (const JointSpec& other : kJoints) has_child |= other.parent == static_cast<int>(&spec - kJoints);
    if (!has_child) joint.end_site = Eigen::Vector3d(0, 0, 0);
    bvh.joints.push_back(joint);
  }
  bvh.frames = BvhFrames::Zero(g.num_frames, 6 + 3 * (kNumJoints - 1));
  auto set = [&](int t, int joint, double z_degrees, double y_degrees, double x_degrees) {
    const int column = 6 + 3 * (joint - 1);
    bvh.frames(t, column) = z_degrees;
    bvh.frames(t, column + 1) = y_degrees;
    bvh.frames(t, column + 2) = x_degrees;
  };
  const double speed = g.stride * g.cycles_per_second / kMetresPerUnit;  // units per second
  // A leg of length 14 units swinging by A sin(phase) moves its foot at 14 A omega cos(phase)
  // relative to the hips: equal to the walking speed at mid-stance.
  const double omega = 2.0 * kPi * g.cycles_per_second;
  const double leg_swing_degrees = speed / (14.0 * omega) * 180.0 / kPi;
  double x = 0.0, z = 0.0;
  for (int t = 0; t < g.num_frames; ++t) {
    const double time = t / g.fps;
    const double phase = 2.0 * kPi * g.cycles_per_second * time;
    const double yaw = g.turn_degrees_per_second * time;
    if (t > 0) {
      x += std::sin(yaw * kPi / 180.0) * speed / g.fps;
      z += std::cos(yaw * kPi / 180.0) * speed / g.fps;
    }
    bvh.frames(t, 0) = x;
    // The hips ride on the straight stance leg (cos(leg phase) <= 0), so its toe stays on
    // the floor: hip joint 1.7 units below the hips, leg 14, toe 0.45 below the ankle.
    const double stance_phase = std::cos(phase) <= 0.0 ? phase : phase + kPi;
    const double stance_hip = leg_swing_degrees * std::sin(stance_phase) * kPi / 180.0;
    bvh.frames(t, 1) = 1.7 + 14.0 * std::cos(stance_hip) + 0.45;
    bvh.frames(t, 2) = z;
    bvh.frames(t, 4) = yaw;
    // Legs: negative x rotation swings a leg forward; knees bend backwards (positive x).
    for (int side = 0; side < 2; ++side) {
      const double leg_phase = phase + side * kPi;
      const int up_leg = side ? 7 : 2, leg = up_leg + 1;
      const double hip = -leg_swing_degrees * std::sin(leg_phase);
      // The knee bends in the swing (cos > 0: the foot moving forward), straight in stance;
      // the ankle keeps the foot level.
      const double knee = g.knee_bend_degrees * std::max(0.0, std::cos(leg_phase));
      set(t, up_leg, 0, 0, hip);
      set(t, leg, 0, 0, knee);
      set(t, leg + 1, 0, 0, -(hip + knee));
      // Arms down from the T-pose and swinging against the opposite leg.
      const int arm = side ? 25 : 18;
      set(t, arm, side ? -75.0 : 75.0, 0, g.arm_swing_degrees * std::sin(leg_phase));
      set(t, arm + 1, 0, side ? -20.0 : 20.0, 0);
    }
    set(t, 12, 0, 0, g.spine_lean_degrees);
  }
  return bvh;
}

int write_synthetic_dataset(const std::string& folder) {
  std::filesystem::create_directories(folder);
  struct Style {
    const char* name;
    double lean, speed_scale, arm_swing;
  };
  const Style styles[] = {{"neutral", 0.0, 1.0, 20.0}, {"old", 20.0, 0.6, 8.0}, {"proud", -8.0, 1.1, 30.0}};
  int files = 0;
  for (const Style& style : styles)
    for (int run = 0; run < 2; ++run)
      for (int take = 0; take < 3; ++take) {
        SyntheticGait g;
        g.num_frames = 150 + 40 * take;
        g.cycles_per_second = (run ? 1.4 : 0.9) * (0.95 + 0.05 * take);
        g.stride = (run ? 2.0 : 1.3) * style.speed_scale;
        g.turn_degrees_per_second = 15.0 * (take - 1);
        g.knee_bend_degrees = run ? 70.0 : 40.0;
        g.arm_swing_degrees = style.arm_swing;
        g.spine_lean_degrees = style.lean;
        char name[64];
        std::snprintf(name, sizeof name, "%s_%s_%03d.bvh", style.name, run ? "13" : "01", take);
        write_bvh_file((std::filesystem::path(folder) / name).string(), synthetic_gait(g));
        ++files;
      }
  return files;
}

}  // namespace svr
