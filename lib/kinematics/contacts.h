// Foot contact detection on world joint positions of the 21-joint skeleton.
#pragma once

#include "core/motion.h"
#include "kinematics/root_frame.h"

namespace svr {

struct ContactOptions {
  double max_speed = 0.3;  // m/s: a foot joint moving faster is not planted
  // m above the joint's standing height (its 5% height quantile over the clip: an ankle
  // stands higher than a toe, and by how much depends on the skeleton)
  double max_height = 0.03;
  // m/s: when above max_speed, a contact that started under max_speed holds while the joint
  // stays under this speed (and under max_height): hysteresis, for motion whose feet creep
  // while they stand. 0: off.
  double hold_speed = 0.0;
  // This share of the hips' horizontal speed at the frame is added to max_speed and
  // hold_speed: a foot that creeps along at a fifth of the body's speed still stands.
  double body_share = 0.0;
};

// m: a foot joint this near its standing height is on the floor: motion-eval measures foot
// sliding there, and footfix grows a stance over such frames.
inline constexpr double kFloorHeight = 0.01;

// Generated motion's contacts (synthesis/synthesis.h, footfix): its feet creep at 0.2 to
// 0.6 m/s while they stand (more in a run) and swing at 2 to 4 m/s, so a stance is a run of
// frames under 0.7 m/s around a moment under 0.3, each plus a fifth of the body's speed.
inline constexpr ContactOptions kGeneratedContacts{
    .max_speed = 0.3, .max_height = 0.03, .hold_speed = 0.7, .body_share = 0.2};

// flags(t, k) for the joints skeleton21::kFootJoints[k]: speed and
// height above standing height both under their thresholds, or, with a hold speed, inside
// a run of frames under the hold speed and max_height that has such a frame. Speeds are
// central differences. Needs fps > 0.
FrameFlags detect_contacts(const Poses& world, double fps, const ContactOptions& options = {});

// Foot sliding: the mean horizontal speed (m/s) of the joints skeleton21::kFootJoints[k]
// over the frame pairs (t-1, t) at which flags(., k) holds at both; 0 when there are none.
// `pairs`, when given, gets their number.
double foot_sliding(const Poses& world, const FrameFlags& flags, double fps, long* pairs = nullptr);

}  // namespace svr
