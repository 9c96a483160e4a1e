#include "character/two_bone_ik.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace svr {
namespace {

using Eigen::Vector3d;

TEST(TwoBoneIk, ReachesKeepsLengthsAndPlane) {
  const Vector3d hip(0, 1, 0), knee(0, 0.55, 0.05), ankle(0, 0.1, 0);
  const Vector3d target(0.05, 0.2, 0.15);
  bool reached = false;
  const Vector3d new_knee = two_bone_ik(hip, knee, ankle, target, &reached);
  EXPECT_TRUE(reached);
  EXPECT_NEAR((new_knee - hip).norm(), (knee - hip).norm(), 1e-12);
  EXPECT_NEAR((target - new_knee).norm(), (ankle - knee).norm(), 1e-12);
  // In the plane through hip, target and the old knee, on the old knee's side.
  const Vector3d normal = (target - hip).cross(knee - hip).normalized();
  EXPECT_NEAR((new_knee - hip).dot(normal), 0.0, 1e-12);
  const Vector3d line = (target - hip).normalized();
  const auto across = [&](const Vector3d& p) { return (p - hip) - (p - hip).dot(line) * line; };
  EXPECT_GT(across(new_knee).dot(across(knee)), 0.0);
}

TEST(TwoBoneIk, UnreachableTargetStretchesTowardsIt) {
  const Vector3d hip(0, 1, 0), knee(0, 0.5, 0.02), ankle(0, 0, 0);
  bool reached = true;
  const Vector3d new_knee = two_bone_ik(hip, knee, ankle, Vector3d(0, -1, 0), &reached);
  EXPECT_FALSE(reached);
  EXPECT_NEAR((new_knee - hip).norm(), (knee - hip).norm(), 1e-12);
  EXPECT_LT(new_knee.y(), 0.5 + 1e-6);
}

TEST(TwoBoneIk, StraightLimbStillBends) {
  const Vector3d hip(0, 1, 0), knee(0, 0.5, 0), ankle(0, 0, 0);
  const Vector3d new_knee = two_bone_ik(hip, knee, ankle, Vector3d(0, 0.2, 0));
  EXPECT_NEAR((new_knee - hip).norm(), 0.5, 1e-12);
  EXPECT_NEAR((Vector3d(0, 0.2, 0) - new_knee).norm(), 0.5, 1e-12);
  EXPECT_TRUE(new_knee.allFinite());
}

TEST(TwoBoneIk, BendsTowardTheGivenDirection) {
  // A knee 1 mm behind a straight leg, its ankle pulled 30 cm up: by default it bends
  // back, with a forward direction it bends forward, at the same lengths.
  const Vector3d hip(0, 1, 0), knee(0, 0.5, -0.001), ankle(0, 0, 0), target(0, 0.3, 0);
  const Vector3d forward(0, 0, 1);
  EXPECT_LT(two_bone_ik(hip, knee, ankle, target).z(), -0.1);
  bool reached = false;
  const Vector3d bent = two_bone_ik(hip, knee, ankle, target, &reached, &forward);
  EXPECT_TRUE(reached);
  EXPECT_GT(bent.z(), 0.1);
  EXPECT_NEAR(bent.x(), 0.0, 1e-12);
  EXPECT_NEAR((bent - hip).norm(), (knee - hip).norm(), 1e-12);
  EXPECT_NEAR((target - bent).norm(), (ankle - knee).norm(), 1e-12);
}

}  // namespace
}  // namespace svr
