// The 21-joint skeleton of the paper (the CMU subset used by Aberman et al. and StyleVR).
// Joint names are the CMU names; every other skeleton reaches them through a joint map
// (formats/joint_map.h). The pose x_t of the model is these 21 joints' local positions.
#pragma once

#include <array>
#include <string_view>

namespace svr::skeleton21 {

inline constexpr int kNumJoints = 21;
inline constexpr int kPoseSize = kNumJoints * 3;

enum Joint : int {
  kHips, kLeftUpLeg, kLeftLeg, kLeftFoot, kLeftToeBase,
  kRightUpLeg, kRightLeg, kRightFoot, kRightToeBase,
  kSpine, kSpine1, kNeck1, kHead,
  kLeftArm, kLeftForeArm, kLeftHand, kLeftHandIndex1,
  kRightArm, kRightForeArm, kRightHand, kRightHandIndex1,
};

inline constexpr std::array<std::string_view, kNumJoints> kJointNames = {
    "Hips",      "LeftUpLeg",   "LeftLeg",  "LeftFoot",  "LeftToeBase",    "RightUpLeg",
    "RightLeg",  "RightFoot",   "RightToeBase", "Spine", "Spine1",         "Neck1",
    "Head",      "LeftArm",     "LeftForeArm", "LeftHand", "LeftHandIndex1", "RightArm",
    "RightForeArm", "RightHand", "RightHandIndex1"};

inline constexpr std::array<int, kNumJoints> kParents = {
    -1, 0, 1, 2, 3, 0, 5, 6, 7, 0, 9, 10, 11, 10, 13, 14, 15, 10, 17, 18, 19};

// The joint on the other side of the body (itself for the spine and head).
inline constexpr std::array<int, kNumJoints> kMirror = {
    0, 5, 6, 7, 8, 1, 2, 3, 4, 9, 10, 11, 12, 17, 18, 19, 20, 13, 14, 15, 16};

// The joints whose floor contacts are tracked, in this order in Contacts::joints.
inline constexpr std::array<int, 4> kFootJoints = {kLeftFoot, kLeftToeBase, kRightFoot,
                                                   kRightToeBase};

// Index of a joint by name, or -1.
int find(std::string_view name);

}  // namespace svr::skeleton21
