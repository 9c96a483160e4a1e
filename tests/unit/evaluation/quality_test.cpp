#include "evaluation/quality.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "kinematics/skeleton21.h"

namespace svr {
namespace {

namespace sk = skeleton21;

// A still pose of the 21 joints: each joint a distinct offset from its parent, the lowest
// joint (a toe) at `floor` height.
Eigen::RowVectorXd still_pose(double floor = 0.0) {
  Eigen::RowVectorXd pose(sk::kPoseSize);
  for (int j = 0; j < sk::kNumJoints; ++j) {
    const Eigen::Vector3d offset(0.02 * (j % 3) - 0.02, 0.1 + 0.01 * j, 0.03 * (j % 2));
    const Eigen::Vector3d parent = j == 0 ? Eigen::Vector3d(0, 0.9, 0) : Eigen::Vector3d(pose.segment<3>(3 * sk::kParents[size_t(j)]));
    pose.segment<3>(3 * j) = j == 0 ? parent : Eigen::Vector3d(parent + (j <= 8 ? -1.0 : 1.0) * offset);
  }
  double lowest = 1e9;
  for (int j = 0; j < sk::kNumJoints; ++j) lowest = std::min(lowest, pose(3 * j + 1));
  for (int j = 0; j < sk::kNumJoints; ++j) pose(3 * j + 1) += floor - lowest;
  return pose;
}

Poses repeated(const Eigen::RowVectorXd& pose, int frames) { return pose.replicate(frames, 1); }

TEST(Jitter, IsZeroForAQuadraticAndSixTimesTheCubicCoefficient) {
  const double fps = 30, a = 0.7;
  Poses quadratic = repeated(still_pose(), 20), cubic = quadratic;
  for (int t = 0; t < 20; ++t) {
    const double s = t / fps;
    for (int j = 0; j < sk::kNumJoints; ++j) {
      quadratic(t, 3 * j) += 2.0 * s * s - s;
      cubic(t, 3 * j + 2) += a * s * s * s + 0.3 * s * s;
    }
  }
  EXPECT_NEAR(jitter(quadratic, fps), 0.0, 1e-9);
  EXPECT_NEAR(jitter(cubic, fps), 6 * a, 1e-6);
  EXPECT_TRUE(std::isnan(jitter(repeated(still_pose(), 3), fps)));
}

TEST(FootSliding, OfFeetDriftingOnTheFloorIsTheirSpeed) {
  const double fps = 30, speed = 0.1;  // m/s along x
  Poses world = repeated(still_pose(), 30);
  for (int t = 0; t < 30; ++t)
    for (int j = 0; j < sk::kNumJoints; ++j) world(t, 3 * j) += speed * t / fps;
  const MotionQuality q = motion_quality(world, fps, {});
  EXPECT_NEAR(q.foot_sliding, 100 * speed, 1e-9);  // cm/s
  EXPECT_EQ(q.sliding_pairs, 4 * 29);
  // The speed threshold of planted-foot detection (0.3 m/s) lets 0.1 m/s pass: all planted.
  EXPECT_DOUBLE_EQ(q.planted_share, 1.0);
  // Feet lifted far above their standing height in half the frames: those are not in contact.
  for (int t = 15; t < 30; ++t)
    for (int j = 0; j < sk::kNumJoints; ++j) world(t, 3 * j + 1) += 0.5;
  EXPECT_NEAR(motion_quality(world, fps, {}).foot_sliding, 100 * speed, 1e-9);
  EXPECT_EQ(motion_quality(world, fps, {}).sliding_pairs, 4 * 14);
}

TEST(BoneDeviation, OfAPoseGrownByFivePercentIsFivePercent) {
  const Eigen::RowVectorXd pose = still_pose();
  Poses world = repeated(pose, 10);
  for (int t = 5; t < 10; ++t) world.row(t) = 1.05 * pose;  // every bone 5% longer
  const std::vector<double> reference = bone_lengths(pose);
  EXPECT_NEAR(bone_deviation(world, reference), 2.5, 1e-9);  // half the frames
  EXPECT_NEAR(bone_deviation(repeated(1.05 * pose, 3), reference), 5.0, 1e-9);
  // Against its own medians a motion of rigid bones does not deviate.
  EXPECT_NEAR(bone_deviation(repeated(1.05 * pose, 3), median_bone_lengths(repeated(1.05 * pose, 3))), 0.0, 1e-12);
  EXPECT_THROW(bone_deviation(world, {1.0, 2.0}), InputError);
}

TEST(FloorPenetration, IsTheMeanDepthOfTheLowestJoint) {
  Poses world = repeated(still_pose(0.01), 4);  // above the floor
  world.row(1) = still_pose(-0.02);
  world.row(3) = still_pose(-0.04);
  EXPECT_NEAR(floor_penetration(world), 100 * (0.02 + 0.04) / 4, 1e-9);
}

TEST(PlantedShare, CountsFramesWithAnyFootPlanted) {
  FrameFlags flags = FrameFlags::Zero(4, 4);
  flags(0, 1) = flags(2, 0) = flags(2, 3) = 1;
  EXPECT_DOUBLE_EQ(planted_share(flags), 0.5);
}

TEST(Combine, WeighsSlidingByPairsAndTheRestByFrames) {
  MotionQuality a, b;
  a.frames = 10, a.sliding_pairs = 1, a.foot_sliding = 4, a.bone_deviation = 1, a.jitter = 2, a.planted_share = 1;
  b.frames = 30, b.sliding_pairs = 3, b.foot_sliding = 8, b.bone_deviation = 3, b.jitter = 4, b.planted_share = 0;
  const MotionQuality all = combine({a, b});
  EXPECT_EQ(all.frames, 40);
  EXPECT_DOUBLE_EQ(all.foot_sliding, 7.0);
  EXPECT_DOUBLE_EQ(all.bone_deviation, 2.5);
  EXPECT_DOUBLE_EQ(all.jitter, (2.0 * 7 + 4.0 * 27) / 34);
  EXPECT_DOUBLE_EQ(all.planted_share, 0.25);
}

TEST(Diversity, OfTakesOffsetByThreeCentimetresIsThreeCentimetres) {
  const Poses first = repeated(still_pose(), 8);
  Poses second = first, third = first;
  for (int j = 0; j < sk::kNumJoints; ++j) second.col(3 * j) = second.col(3 * j).array() + 0.03;
  for (int j = 0; j < sk::kNumJoints; ++j) third.col(3 * j + 2) = third.col(3 * j + 2).array() + 0.04;
  EXPECT_NEAR(pose_diversity({first, second}), 3.0, 1e-9);
  // Pairs 3, 4 and 5 cm apart.
  EXPECT_NEAR(pose_diversity({first, second, third}), 4.0, 1e-9);
  EXPECT_TRUE(std::isnan(pose_diversity({first})));
}

// Two takes of one cyclic motion, the second a quarter of a cycle later: apart frame by
// frame, the same at their best match in time.
TEST(Diversity, ShiftedMatchesTakesOutOfPhase) {
  const int frames = 60, period = 20;
  Poses first(frames, 63), later(frames, 63);
  for (int t = 0; t < frames; ++t)
    for (int c = 0; c < 63; ++c) {
      first(t, c) = 0.1 * std::sin(2 * M_PI * t / period + c);
      later(t, c) = 0.1 * std::sin(2 * M_PI * (t + 5) / period + c);
    }
  EXPECT_GT(pose_diversity({first, later}), 5.0);
  EXPECT_NEAR(pose_diversity({first, later}, kDiversityShiftFrames), 0.0, 1e-9);
  EXPECT_NEAR(pose_diversity({later, first}, kDiversityShiftFrames), 0.0, 1e-9);
  // A shift that leaves less than half of the shorter take in common is not tried: takes of
  // 8 frames are shifted by 4 at most, and the match at 5 is not found.
  EXPECT_GT(pose_diversity({first.topRows(8), later.topRows(8)}, kDiversityShiftFrames), 1.0);
  EXPECT_NEAR(pose_diversity({first.topRows(10), later.topRows(10)}, kDiversityShiftFrames), 0.0, 1e-9);
  // Takes offset in space stay apart whatever the shift.
  Poses offset = first;
  for (int j = 0; j < sk::kNumJoints; ++j) offset.col(3 * j) = offset.col(3 * j).array() + 0.03;
  EXPECT_NEAR(pose_diversity({first, offset}, kDiversityShiftFrames), 3.0, 1e-9);
}

TEST(PoseDistance, LoopsAShorterTarget) {
  Poses target = repeated(still_pose(), 2);
  for (int j = 0; j < sk::kNumJoints; ++j) target(1, 3 * j) += 0.02;
  Poses result = repeated(still_pose(), 4);  // frames 1 and 3 meet target frame 1: 2 cm off
  EXPECT_NEAR(pose_distance(result, target), 1.0, 1e-9);
}

}  // namespace
}  // namespace svr
