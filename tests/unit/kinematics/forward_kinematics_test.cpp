#include "kinematics/forward_kinematics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/conventions.h"
#include "core/error.h"

namespace svr {
namespace {

using Eigen::AngleAxisd;
using Eigen::Quaterniond;
using Eigen::Vector3d;

constexpr double kTolerance = 1e-12;

Quaterniond about(const Vector3d& axis, double degrees) {
  return Quaterniond(AngleAxisd(degrees * kPi / 180.0, axis));
}

JointTransforms chain(const std::vector<Quaterniond>& rotations,
                      const std::vector<Vector3d>& translations) {
  return JointTransforms{rotations, translations};
}

void expect_near(const Vector3d& actual, const Vector3d& expected) {
  EXPECT_LT((actual - expected).norm(), kTolerance)
      << "actual " << actual.transpose() << ", expected " << expected.transpose();
}

void expect_same_rotation(const Quaterniond& actual, const Quaterniond& expected) {
  EXPECT_LT(actual.angularDistance(expected), 1e-9);
}

TEST(ForwardKinematics, RootAloneKeepsItsLocalTransform) {
  const JointTransforms local = chain({about(Vector3d::UnitY(), 30)}, {Vector3d(1, 2, 3)});
  JointTransforms world;
  forward_kinematics({-1}, local, world);
  ASSERT_EQ(world.num_joints(), 1);
  expect_near(world.translations[0], Vector3d(1, 2, 3));
  expect_same_rotation(world.rotations[0], local.rotations[0]);
}

TEST(ForwardKinematics, TranslationsAddAlongAChainWithoutRotation) {
  const Quaterniond identity = Quaterniond::Identity();
  const JointTransforms local = chain({identity, identity, identity},
                                      {Vector3d(1, 0, 0), Vector3d(0, 2, 0), Vector3d(0, 0, 3)});
  JointTransforms world;
  forward_kinematics({-1, 0, 1}, local, world);
  expect_near(world.translations[0], Vector3d(1, 0, 0));
  expect_near(world.translations[1], Vector3d(1, 2, 0));
  expect_near(world.translations[2], Vector3d(1, 2, 3));
}

TEST(ForwardKinematics, NinetyDegreesAboutZMovesTheChildFromXToY) {
  // Root at the origin turned 90 degrees about z; the child sits 1 along the root's x.
  const JointTransforms local = chain({about(Vector3d::UnitZ(), 90), Quaterniond::Identity()},
                                      {Vector3d::Zero(), Vector3d(1, 0, 0)});
  JointTransforms world;
  forward_kinematics({-1, 0}, local, world);
  expect_near(world.translations[1], Vector3d(0, 1, 0));
}

TEST(ForwardKinematics, RotationsAccumulateDownTheChain) {
  // Each joint turns 90 degrees about z, bones of length 1 along the parent's x:
  // joint 1 at (0, 1, 0), joint 2 at (-1, 1, 0), joint 3 at (-1, 0, 0).
  const Quaterniond quarter = about(Vector3d::UnitZ(), 90);
  const JointTransforms local =
      chain({quarter, quarter, quarter, quarter},
            {Vector3d::Zero(), Vector3d(1, 0, 0), Vector3d(1, 0, 0), Vector3d(1, 0, 0)});
  JointTransforms world;
  forward_kinematics({-1, 0, 1, 2}, local, world);
  expect_near(world.translations[1], Vector3d(0, 1, 0));
  expect_near(world.translations[2], Vector3d(-1, 1, 0));
  expect_near(world.translations[3], Vector3d(-1, 0, 0));
  expect_same_rotation(world.rotations[1], about(Vector3d::UnitZ(), 180));
  expect_same_rotation(world.rotations[3], Quaterniond::Identity());  // 360 degrees
}

TEST(ForwardKinematics, ParentRotationIsAppliedOnTheLeft) {
  // world(child) = Rz(90) * Rx(90): Rx takes y to z, then Rz leaves z alone.
  // The other order, Rx(90) * Rz(90), would take y to -x.
  const JointTransforms local = chain({about(Vector3d::UnitZ(), 90), about(Vector3d::UnitX(), 90)},
                                      {Vector3d::Zero(), Vector3d::Zero()});
  JointTransforms world;
  forward_kinematics({-1, 0}, local, world);
  expect_near(world.rotations[1] * Vector3d::UnitY(), Vector3d(0, 0, 1));
  expect_near(world_point(world, 1, Vector3d::UnitX()), Vector3d(0, 1, 0));
}

TEST(ForwardKinematics, RootTranslationAndRotationCarryTheChild) {
  // Root at (1, 2, 3) turned 90 degrees about y: its z axis points along world +x.
  const JointTransforms local = chain({about(Vector3d::UnitY(), 90), Quaterniond::Identity()},
                                      {Vector3d(1, 2, 3), Vector3d(0, 0, 1)});
  JointTransforms world;
  forward_kinematics({-1, 0}, local, world);
  expect_near(world.translations[1], Vector3d(2, 2, 3));
  expect_near(world_point(world, 1, Vector3d(0, 0, 1)), Vector3d(3, 2, 3));
}

TEST(ForwardKinematics, BranchesAndSeveralRootsAreIndependent) {
  const Quaterniond identity = Quaterniond::Identity();
  const JointTransforms local =
      chain({about(Vector3d::UnitZ(), 90), identity, identity, identity, identity},
            {Vector3d::Zero(), Vector3d(1, 0, 0), Vector3d(0, 1, 0), Vector3d(5, 0, 0),
             Vector3d(1, 0, 0)});
  JointTransforms world;
  forward_kinematics({-1, 0, 0, -1, 3}, local, world);
  expect_near(world.translations[1], Vector3d(0, 1, 0));
  expect_near(world.translations[2], Vector3d(-1, 0, 0));
  expect_near(world.translations[4], Vector3d(6, 0, 0));  // second root, unrotated
}

TEST(ForwardKinematics, ReusedOutputDoesNotReallocate) {
  const JointTransforms local = chain({about(Vector3d::UnitX(), 10), about(Vector3d::UnitY(), 20)},
                                      {Vector3d(0, 1, 0), Vector3d(1, 0, 0)});
  JointTransforms world;
  forward_kinematics({-1, 0}, local, world);
  const Quaterniond* rotations = world.rotations.data();
  const Vector3d* translations = world.translations.data();
  forward_kinematics({-1, 0}, local, world);
  EXPECT_EQ(world.rotations.data(), rotations);
  EXPECT_EQ(world.translations.data(), translations);
}

TEST(ForwardKinematics, RejectsParentsNotInTopologicalOrder) {
  const Quaterniond identity = Quaterniond::Identity();
  const JointTransforms local =
      chain({identity, identity, identity}, {Vector3d::Zero(), Vector3d::Zero(), Vector3d::Zero()});
  JointTransforms world;
  try {
    forward_kinematics({-1, 2, 0}, local, world);
    FAIL() << "a parent after its child was accepted";
  } catch (const InputError& error) {
    EXPECT_EQ(error.where(), "parents[1]");
    EXPECT_NE(std::string(error.what()).find("topological"), std::string::npos) << error.what();
  }
  EXPECT_THROW(forward_kinematics({0, 0, 1}, local, world), InputError);    // its own parent
  EXPECT_THROW(forward_kinematics({-1, -2, 1}, local, world), InputError);  // below -1
  EXPECT_NO_THROW(check_topological_order({-1, 0, 1}));
}

TEST(ForwardKinematics, RejectsMismatchedSizes) {
  const JointTransforms local =
      chain({Quaterniond::Identity()}, {Vector3d::Zero(), Vector3d::Zero()});
  JointTransforms world;
  EXPECT_THROW(forward_kinematics({-1, 0}, local, world), InputError);
  EXPECT_THROW(forward_kinematics({-1}, local, world), InputError);
}

}  // namespace
}  // namespace svr
