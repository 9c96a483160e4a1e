#include "kinematics/contacts.h"

#include <gtest/gtest.h>

#include "kinematics/skeleton21.h"

namespace svr {
namespace {

namespace sk = skeleton21;

TEST(Contacts, PlantedSlowAndLowFootOnly) {
  const int frames = 60;
  Poses world = Poses::Zero(frames, sk::kPoseSize);
  for (int t = 0; t < frames; ++t) {
    // Left ankle planted at its standing height 0.08 m; right ankle sweeping forward at
    // 1 m/s; left toe lifted 0.1 m above its standing height in the second half.
    world(t, 3 * sk::kLeftFoot + 1) = 0.08;
    world(t, 3 * sk::kRightFoot + 2) = t / 30.0;
    world(t, 3 * sk::kLeftToeBase + 1) = t < 30 ? 0.0 : 0.1;
  }
  const FrameFlags flags = detect_contacts(world, 30.0);
  EXPECT_EQ(flags.col(0).cast<int>().sum(), frames);  // planted, though 8 cm up
  EXPECT_EQ(flags.col(2).cast<int>().sum(), 0);       // too fast
  EXPECT_EQ(flags(10, 1), 1);
  EXPECT_EQ(flags(50, 1), 0);                         // too high
  EXPECT_EQ(flags.col(3).cast<int>().sum(), frames);  // right toe, still on the floor
}

}  // namespace
}  // namespace svr
