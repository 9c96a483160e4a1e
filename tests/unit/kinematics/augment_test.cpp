#include "kinematics/augment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"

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

// The largest frame-to-frame move of any joint of the root-local poses, metres.
double largest_step(const Poses& local) {
  double largest = 0.0;
  for (Eigen::Index t = 1; t < local.rows(); ++t)
    for (int j = 0; j < 21; ++j)
      largest = std::max(largest, (local.row(t).segment<3>(3 * j) - local.row(t - 1).segment<3>(3 * j)).norm());
  return largest;
}

TEST(Augment, StitchPlaysTheSecondClipOnFromTheFirstWithoutAJump) {
  SyntheticGait gait;
  gait.num_frames = 160;  // 40 frames at 30 fps
  ImportOptions options;
  options.style = "neutral";
  options.content = "run";
  const Clip a = import_bvh(synthetic_gait(gait), "a.bvh", options);
  gait.knee_bend_degrees = 50.0;
  gait.turn_degrees_per_second = 25.0;
  const Clip b = import_bvh(synthetic_gait(gait), "b.bvh", options);
  const Clip joined = stitch(a, b, 3, 20);
  EXPECT_EQ(joined.name, "a.bvh");
  EXPECT_EQ(joined.content, "run");
  // Cuts in a's last 20 frames and b's first 20: between 40 + 40 - 2 * 20 + 1 - 7 and 80 - 7.
  EXPECT_GE(joined.num_frames(), 34);
  EXPECT_LE(joined.num_frames(), 73);
  EXPECT_GT(joined.num_frames(), a.num_frames());
  // It starts as a, on a's path, and no joint moves further in a frame than in a or b.
  EXPECT_LT(max_difference(joined.world.topRows(10), a.world.topRows(10)), 1e-6);
  EXPECT_LT(largest_step(joined.local), 1.2 * std::max(largest_step(a.local), largest_step(b.local)));
  // b's turn carries on after the cut.
  EXPECT_GT(std::abs(joined.displacements.bottomRows(10).col(2).mean()), 0.5 * std::abs(b.displacements.col(2).mean()));
}

TEST(Augment, StitchRefusesClipsTooShortToBlend) {
  const Clip clip = synthetic_clip(0.0);
  Clip short_clip = clip;
  short_clip.name = "short.bvh";
  for (Poses* p : {&short_clip.world, &short_clip.root, &short_clip.local, &short_clip.displacements})
    *p = p->topRows(7).eval();
  short_clip.contacts = clip.contacts.topRows(7).eval();
  EXPECT_THROW(stitch(clip, short_clip, 3, 10), InputError);
  EXPECT_NO_THROW(stitch(clip, short_clip, 2, 10));
}

}  // namespace
}  // namespace svr
