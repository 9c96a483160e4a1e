#include "kinematics/augment.h"

#include <gtest/gtest.h>

#include "formats/bvh_import.h"
#include "formats/synthetic_bvh.h"

namespace svr {
namespace {

Clip synthetic_clip(double turn) {
  SyntheticGait gait;
  gait.turn_degrees_per_second = turn;
  ImportOptions options;
  options.style = "neutral";
  options.content = "walk";
  return import_bvh(synthetic_gait(gait), "synthetic.bvh", options);
}

double max_difference(const Poses& a, const Poses& b) { return (a - b).cwiseAbs().maxCoeff(); }

TEST(Augment, MirroringTwiceIsTheIdentity) {
  const Clip clip = synthetic_clip(20.0);
  const Clip twice = mirror(mirror(clip));
  EXPECT_EQ(max_difference(twice.world, clip.world), 0.0);
  EXPECT_EQ(max_difference(twice.local, clip.local), 0.0);
  EXPECT_EQ(max_difference(twice.displacements, clip.displacements), 0.0);
  EXPECT_LT(max_difference(twice.root, clip.root), 1e-12);
  EXPECT_TRUE(twice.contacts == clip.contacts);
}

TEST(Augment, MirrorEqualsTheRepresentationOfTheMirroredWorld) {
  const Clip clip = synthetic_clip(-30.0);
  const Clip mirrored = mirror(clip);
  const Clip rebuilt = make_clip(mirrored.world, clip.fps);
  EXPECT_LT(max_difference(rebuilt.local, mirrored.local), 1e-9);
  EXPECT_LT(max_difference(rebuilt.displacements, mirrored.displacements), 1e-9);
  EXPECT_LT(max_difference(rebuilt.root, mirrored.root), 1e-9);
  EXPECT_TRUE(rebuilt.contacts == mirrored.contacts);
  // A left turn becomes a right turn: the summed heading change changes sign.
  EXPECT_NEAR(mirrored.displacements.col(2).sum(), -clip.displacements.col(2).sum(), 1e-9);
  EXPECT_LT(clip.displacements.col(2).sum(), -0.1);
}

TEST(Augment, ReversedClipWalksBackwards) {
  const Clip clip = synthetic_clip(0.0);
  const Clip reversed = reverse_time(clip);
  ASSERT_EQ(reversed.num_frames(), clip.num_frames());
  EXPECT_GT(clip.displacements.col(1).mean(), 0.01);
  EXPECT_LT(reversed.displacements.col(1).mean(), -0.01);
  EXPECT_EQ(max_difference(reversed.world.colwise().reverse(), clip.world), 0.0);
  EXPECT_LT(max_difference(reverse_time(reversed).local, clip.local), 1e-9);
}

}  // namespace
}  // namespace svr
