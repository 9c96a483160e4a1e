#include "core/motion.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/conventions.h"
#include "core/error.h"

namespace svr {
namespace {

Motion two_joint_motion(int frames) {
  Motion m;
  m.fps = 30;
  m.skeleton = Skeleton{{"root", "tip"}, {-1, 0}, {Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 1, 0)}};
  m.positions = FrameMatrix::Zero(frames, 6);
  m.style = LabelTrack::constant("proud", frames);
  return m;
}

TEST(Conventions, WrapAngleKeepsHalfOpenRange) {
  EXPECT_DOUBLE_EQ(wrap_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), kPi);
  EXPECT_NEAR(wrap_angle(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(-7 * kPi / 2), kPi / 2, 1e-12);
}

TEST(Motion, ValidMotionPasses) {
  const Motion m = two_joint_motion(4);
  EXPECT_EQ(m.num_frames(), 4);
  EXPECT_EQ(m.num_joints(), 2);
  EXPECT_NO_THROW(m.validate());
}

TEST(Motion, FrameCountsMustAgree) {
  Motion m = two_joint_motion(4);
  m.root = FrameMatrix::Zero(3, 3);
  try {
    m.validate();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "root");
    EXPECT_NE(std::string(e.what()).find("3 frames but the motion has 4"), std::string::npos);
  }
}

TEST(Motion, NonFiniteValueNamesFrame) {
  Motion m = two_joint_motion(4);
  m.positions(2, 4) = NAN;
  try {
    m.validate();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "frame 2, positions");
  }
}

TEST(Motion, WidthMustMatchSkeleton) {
  Motion m = two_joint_motion(4);
  m.positions = FrameMatrix::Zero(4, 9);
  EXPECT_THROW(m.validate(), InputError);
}

TEST(Motion, LabelIndexOutOfRange) {
  Motion m = two_joint_motion(4);
  m.style->index[1] = 3;
  EXPECT_THROW(m.validate(), InputError);
}

TEST(Motion, BadFrameRate) {
  Motion m = two_joint_motion(4);
  m.fps = -1;
  EXPECT_THROW(m.validate(), InputError);
  m.fps = 0;  // unknown is allowed (a bare NPY)
  EXPECT_NO_THROW(m.validate());
}

TEST(Skeleton, ParentsMustComeFirst) {
  Skeleton s{{"a", "b"}, {1, -1}, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}};
  EXPECT_THROW(s.validate(), InputError);
  s = {{"a", "a"}, {-1, 0}, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}};
  EXPECT_THROW(s.validate(), InputError);
}

}  // namespace
}  // namespace svr
