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

TEST(Contacts, HoldSpeedKeepsACreepingFootPlanted) {
  // The left ankle stands still for 10 frames, creeps at 0.5 m/s for 20 and swings at 2 m/s;
  // the right ankle creeps at 0.5 m/s throughout, never slow enough to be planted.
  const int frames = 40;
  Poses world = Poses::Zero(frames, sk::kPoseSize);
  double z = 0.0;
  for (int t = 0; t < frames; ++t) {
    if (t > 0) z += (t < 10 ? 0.0 : t < 30 ? 0.5 : 2.0) / 30.0;
    world(t, 3 * sk::kLeftFoot + 2) = z;
    world(t, 3 * sk::kRightFoot + 2) = 0.5 * t / 30.0;
  }
  const FrameFlags plain = detect_contacts(world, 30.0);
  EXPECT_EQ(plain.col(0).cast<int>().sum(), 10);  // frames 0 to 9 (central differences)
  ContactOptions hold;
  hold.hold_speed = 0.7;
  const FrameFlags held = detect_contacts(world, 30.0, hold);
  EXPECT_EQ(held.col(0).cast<int>().sum(), 29);   // frames 0 to 28; frame 29 reaches into the swing
  EXPECT_EQ(held(28, 0), 1);
  EXPECT_EQ(held(29, 0), 0);
  EXPECT_EQ(held.col(2).cast<int>().sum(), 0);
  // With the hips moving at 2 m/s and a fifth of their speed added, the right ankle's
  // creep is slow enough to stand.
  for (int t = 0; t < frames; ++t) world(t, 3 * sk::kHips + 2) = 2.0 * t / 30.0;
  ContactOptions body = hold;
  body.body_share = 0.2;
  EXPECT_EQ(detect_contacts(world, 30.0, body).col(2).cast<int>().sum(), frames);
  EXPECT_EQ(detect_contacts(world, 30.0, hold).col(2).cast<int>().sum(), 0);
  // Without a hold speed above max_speed, the hold changes nothing.
  hold.hold_speed = 0.2;
  EXPECT_EQ(detect_contacts(world, 30.0, hold), plain);
}

}  // namespace
}  // namespace svr
