#include "kinematics/skeleton21.h"

#include <gtest/gtest.h>

#include <string>

namespace svr::skeleton21 {
namespace {

TEST(Skeleton21, IndicesMatchTheirNames) {
  EXPECT_EQ(kJointNames[kLeftUpLeg], "LeftUpLeg");
  EXPECT_EQ(kJointNames[kRightArm], "RightArm");
  EXPECT_EQ(kJointNames[kLeftToeBase], "LeftToeBase");
  EXPECT_EQ(kJointNames[kRightHandIndex1], "RightHandIndex1");
  EXPECT_EQ(find("Spine1"), kSpine1);
  EXPECT_EQ(find("Tail"), -1);
}

TEST(Skeleton21, MirrorSwapsLeftAndRightNames) {
  for (int j = 0; j < kNumJoints; ++j) {
    std::string name(kJointNames[j]);
    if (name.rfind("Left", 0) == 0) name.replace(0, 4, "Right");
    else if (name.rfind("Right", 0) == 0) name.replace(0, 5, "Left");
    EXPECT_EQ(kJointNames[kMirror[j]], name);
    EXPECT_EQ(kMirror[kMirror[j]], j);
  }
}

TEST(Skeleton21, ParentsAreTheCmuSubset) {
  EXPECT_EQ(kJointNames[kParents[kLeftArm]], "Spine1");
  EXPECT_EQ(kJointNames[kParents[kNeck1]], "Spine1");
  EXPECT_EQ(kJointNames[kParents[kLeftFoot]], "LeftLeg");
  for (int j = 1; j < kNumJoints; ++j) EXPECT_LT(kParents[j], j);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(kParents[kMirror[j]], j ? kMirror[kParents[j]] : -1);
}

}  // namespace
}  // namespace svr::skeleton21
