// Foot and hand clean-up (paper Sec. IV-C): feet pinned to the floor while they stand on
// it, hand jitter filtered.
//
// Feet (paper Algorithm 1, per foot). Contacts are the stream's own, or detected
// (kinematics/contacts.h, kGeneratedContacts by default) when it has none or when asked. A
// foot's stance is a run of frames in which its ankle or toe is in contact, grown over the
// frames next to it in which the ankle or toe is on the floor (`floor_height`). Through a
// stance the foot is moved against the planted joint's drift (the ankle while it is in
// contact, else the toe), so that the planted joint stays on one place, its average over
// the stance, and the foot pivots on it as it rolls from heel to toe; at every frame the
// leg is solved to put the ankle there by two-bone inverse kinematics (character/
// two_bone_ik.h, bone lengths kept; the knee and the soft reach as in footfix.cpp
// solve_leg), and the foot keeps the stream's orientation. Over
// `blend_frames` frames before and after a stance the stance's correction at that end
// fades out by a raised cosine, added to where the foot is, so that nothing pops and the
// swing keeps its own motion. The knees' moves are low-passed over time
// (`knee_smoothing_hz`), the shin and foot turned toward their places from the knee.
//
// Hands: the wrist relative to the elbow and the hand tip relative to the wrist are
// filtered over time by a binomial (discrete Gaussian) window of `hand_window` frames,
// 3 as in the paper (weights 1/4, 1/2, 1/4); on a rotation stream, the local rotations of
// the elbow and wrist joints are.
//
// On a rotation stream (retarget) the changes are made to the joint rotations and the
// positions follow by forward kinematics; on a positions-only stream, to the positions.
#pragma once

#include "character/rig.h"
#include "core/motion.h"
#include "kinematics/contacts.h"

namespace svr {

struct FootfixOptions {
  ContactOptions contacts = kGeneratedContacts;  // detection thresholds
  bool detect = false;      // detect contacts even when the stream has them
  int blend_frames = 5;
  // m: a pinned ankle within this of its leg's full reach is eased toward the hip (soft
  // inverse kinematics), so that the leg does not snap straight; 0: exact.
  double soft_reach = 0.02;
  // m: a stance grows over the frames next to it in which the foot's ankle or toe is this
  // near its standing height, on the floor (footfix.cpp grow_stances); 0: off.
  double floor_height = kFloorHeight;
  // Hz: the knees' moves (from the stream's knee to the solved one) are low-passed
  // (kinematics/low_pass.h), each ankle and toe then turned toward its place from its
  // knee; 0, or half the frame rate or more: not filtered.
  double knee_smoothing_hz = 4.0;
  int hand_window = 3;      // odd; 1 leaves the hands as they are
};

struct FootfixReport {
  double sliding_before = 0.0;  // m/s, kinematics/contacts.h foot_sliding(), same contacts
  double sliding_after = 0.0;
  long contact_pairs = 0;       // frame pairs in contact, summed over the foot joints
  int contact_runs = 0;          // stances, summed over the feet
  int unreachable_frames = 0;   // frames where a pinned ankle was out of the leg's reach
  double largest_miss = 0.0;    // m: the farthest an ankle stayed from its place
  bool detected = false;        // the contacts were detected, not the stream's
};

// `rig` places the 21 joints on the stream's skeleton for a rotation stream
// (formats/rig_file.h rig_of_skeleton); null for a positions-only stream of the 21 joints.
// Needs fps. Throws InputError on a stream it cannot work on.
Motion footfix(const Motion& input, const Rig* rig, const FootfixOptions& options, FootfixReport& report);

}  // namespace svr
