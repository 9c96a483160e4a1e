#include "kinematics/root_frame.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/conventions.h"
#include "kinematics/skeleton21.h"

namespace svr {
namespace {

namespace sk = skeleton21;

// A standing figure facing `yaw` at (x, z): left hip and arm on the figure's left.
Poses figure(int frames, double x0, double z0, double yaw, double step = 0.0) {
  Poses world = Poses::Zero(frames, sk::kPoseSize);
  for (int t = 0; t < frames; ++t) {
    const Eigen::Vector3d forward(std::sin(yaw), 0, std::cos(yaw));
    const Eigen::Vector3d left(std::cos(yaw), 0, -std::sin(yaw));
    const Eigen::Vector3d base = Eigen::Vector3d(x0, 0, z0) + t * step * forward;
    for (int j = 0; j < sk::kNumJoints; ++j) world.row(t).segment<3>(3 * j) = (base + Eigen::Vector3d(0, 1, 0)).transpose();
    world.row(t).segment<3>(3 * sk::kLeftUpLeg) = (base + 0.1 * left + Eigen::Vector3d(0, 0.9, 0)).transpose();
    world.row(t).segment<3>(3 * sk::kRightUpLeg) = (base - 0.1 * left + Eigen::Vector3d(0, 0.9, 0)).transpose();
    world.row(t).segment<3>(3 * sk::kLeftArm) = (base + 0.2 * left + Eigen::Vector3d(0, 1.4, 0)).transpose();
    world.row(t).segment<3>(3 * sk::kRightArm) = (base - 0.2 * left + Eigen::Vector3d(0, 1.4, 0)).transpose();
    world.row(t).segment<3>(3 * sk::kHips) = (base + Eigen::Vector3d(0, 0.95, 0)).transpose();
  }
  return world;
}

TEST(RootFrame, HeadingFollowsTheYawConvention) {
  for (double yaw : {0.0, 0.5, kPi / 2, -2.0, 3.0}) {
    const Poses root = root_trajectory(figure(5, 1.0, -2.0, yaw), 30.0);
    EXPECT_NEAR(root(2, 0), 1.0, 1e-9);
    EXPECT_NEAR(root(2, 1), -2.0, 1e-9);
    EXPECT_NEAR(wrap_angle(root(2, 2) - yaw), 0.0, 1e-9) << "yaw " << yaw;
  }
}

TEST(RootFrame, WalkingForwardIsPositiveDz) {
  const Poses root = root_trajectory(figure(20, 0, 0, 1.0, 0.05), 30.0, {0.0, 0.0});
  const Poses d = displacements_from_root(root);
  EXPECT_EQ(d.row(0).norm(), 0.0);
  for (int t = 1; t < 20; ++t) {
    EXPECT_NEAR(d(t, 0), 0.0, 1e-9);
    EXPECT_NEAR(d(t, 1), 0.05, 1e-9);
    EXPECT_NEAR(d(t, 2), 0.0, 1e-9);
  }
}

TEST(RootFrame, DisplacementsIntegrateBackToTheRoot) {
  Poses root(50, 3);
  for (int t = 0; t < 50; ++t) root.row(t) << std::sin(0.1 * t), 0.03 * t * t, wrap_angle(0.2 * t - 1.0);
  const Poses back = root_from_displacements(displacements_from_root(root), root.row(0).transpose());
  for (int t = 0; t < 50; ++t) {
    EXPECT_NEAR(back(t, 0), root(t, 0), 1e-9);
    EXPECT_NEAR(back(t, 1), root(t, 1), 1e-9);
    EXPECT_NEAR(wrap_angle(back(t, 2) - root(t, 2)), 0.0, 1e-9);
  }
}

TEST(RootFrame, LocalPoseRoundTripAndFacesPlusZ) {
  const Poses world = figure(3, 2.0, 1.0, 0.7);
  const Poses root = root_trajectory(world, 30.0);
  const Poses local = to_local_poses(world, root);
  EXPECT_NEAR((to_world_poses(local, root) - world).cwiseAbs().maxCoeff(), 0.0, 1e-12);
  // In the root frame the left hip is at +x and the hips over the origin.
  EXPECT_NEAR(local(0, 3 * sk::kLeftUpLeg), 0.1, 1e-9);
  EXPECT_NEAR(local(0, 3 * sk::kLeftUpLeg + 2), 0.0, 1e-9);
  EXPECT_NEAR(local(0, 3 * sk::kHips), 0.0, 1e-9);
}

TEST(RootFrame, GaussianSmoothKeepsConstantsAndMeans) {
  Poses values(40, 1);
  for (int t = 0; t < 40; ++t) values(t, 0) = t % 2 ? 1.0 : -1.0;
  const Poses smooth = gaussian_smooth(values, 3.0);
  EXPECT_LT(smooth.middleRows(10, 20).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_NEAR(gaussian_smooth(Poses::Constant(10, 2, 4.0), 2.0).maxCoeff(), 4.0, 1e-12);
}

TEST(RootFrame, GaussianSmoothKeepsASteadyMotionUpToTheEnds) {
  // A straight walk at 1.2 m/s, smoothed over more frames than it has: not slowed at its ends.
  Poses line(20, 2);
  for (int t = 0; t < 20; ++t) line.row(t) << 0.5, 1.2 * t / 30.0;
  EXPECT_LT((gaussian_smooth(line, 9.0) - line).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(RootFrame, FloorIsALowFootQuantile) {
  Poses world = figure(100, 0, 0, 0);
  for (int t = 0; t < 100; ++t)
    for (int j : sk::kFootJoints) world(t, 3 * j + 1) = 0.2 + 0.01 * t + (j == sk::kLeftToeBase ? 0.04 : 0.0);
  EXPECT_NEAR(floor_height(world), 0.2 + 0.01 * 4 + 0.02, 1e-12);
}

}  // namespace
}  // namespace svr
