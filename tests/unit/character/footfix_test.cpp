#include "character/footfix.h"

#include <gtest/gtest.h>

#include "character/retarget.h"
#include "unit/character/character_test_util.h"
#include "core/error.h"

namespace svr {
namespace {

namespace sk = skeleton21;

// A motion whose left foot slides while the stream says it stands (frames 10 to 29).
Motion sliding_motion() {
  Motion motion = test::posed_motion(builtin_avatar(), 50, 0.15, 21, 0.0);
  Contacts contacts{{"LeftFoot", "LeftToeBase", "RightFoot", "RightToeBase"}, FrameFlags::Zero(50, 4)};
  contacts.flags.block(10, 0, 20, 2).setOnes();
  motion.contacts = contacts;
  return motion;
}

// Pinned exactly, without the soft reach that eases a nearly straight leg or the filter on
// the knees' moves, through the stance the stream gives (its foot slides on the floor all
// along: grown over the frames on the floor, the stance would be the whole motion).
FootfixOptions exact() {
  FootfixOptions options;
  options.soft_reach = 0.0;
  options.knee_smoothing_hz = 0.0;
  options.floor_height = 0.0;
  return options;
}

double bone(const Motion& m, int t, int a, int b) {
  return (test::joint_position(m, t, a) - test::joint_position(m, t, b)).norm();
}

TEST(Footfix, PinsTheFootOnPositionsAndKeepsTheLegsBones) {
  const Motion input = sliding_motion();
  FootfixReport report;
  const Motion output = footfix(input, nullptr, exact(), report);
  EXPECT_FALSE(report.detected);
  EXPECT_EQ(report.contact_runs, 1);  // one stance of the left foot
  EXPECT_GT(report.sliding_before, 0.05);
  EXPECT_LT(report.sliding_after, 0.2 * report.sliding_before);
  // Where the leg reaches the run's average, the ankle is there.
  Eigen::Vector3d pinned = Eigen::Vector3d::Zero();
  for (int t = 10; t < 30; ++t) pinned += test::joint_position(input, t, sk::kLeftFoot) / 20.0;
  int reached = 0;
  for (int t = 10; t < 30; ++t) {
    const auto p = [&](int k) { return test::joint_position(input, t, k); };
    const double reach = (p(sk::kLeftLeg) - p(sk::kLeftUpLeg)).norm() + (p(sk::kLeftFoot) - p(sk::kLeftLeg)).norm();
    if ((pinned - p(sk::kLeftUpLeg)).norm() > reach - 1e-6) continue;
    ++reached;
    EXPECT_LT((test::joint_position(output, t, sk::kLeftFoot) - pinned).norm(), 1e-5) << "frame " << t;
  }
  EXPECT_GE(reached, 10);
  for (int t = 0; t < 50; ++t) {
    for (const int k : {sk::kLeftLeg, sk::kLeftFoot, sk::kLeftToeBase})
      EXPECT_NEAR(bone(output, t, k, sk::kParents[k]), bone(input, t, k, sk::kParents[k]), 1e-5);
    EXPECT_EQ(test::joint_position(output, t, sk::kHips), test::joint_position(input, t, sk::kHips));
  }
  // Far from the run, nothing moves; next to it, the foot eases in.
  EXPECT_EQ(test::joint_position(output, 2, sk::kLeftFoot), test::joint_position(input, 2, sk::kLeftFoot));
  const double step_in = (test::joint_position(output, 9, sk::kLeftFoot) - test::joint_position(output, 8, sk::kLeftFoot)).norm();
  EXPECT_LT(step_in, 0.05);
}

TEST(Footfix, TheFootPivotsOnItsToeAfterTheHeelLifts) {
  // The left ankle stands in frames 10 to 19, the toe in frames 10 to 29: one stance, and
  // from frame 20 the toe is the planted joint.
  Motion input = sliding_motion();
  input.contacts->flags.block(20, 0, 10, 1).setZero();
  FootfixReport report;
  const Motion output = footfix(input, nullptr, exact(), report);
  EXPECT_EQ(report.contact_runs, 1);
  double toe_in = 0.0, toe_out = 0.0;
  for (int t = 21; t < 30; ++t) {
    toe_in += (test::joint_position(input, t, sk::kLeftToeBase) - test::joint_position(input, t - 1, sk::kLeftToeBase)).norm();
    toe_out += (test::joint_position(output, t, sk::kLeftToeBase) - test::joint_position(output, t - 1, sk::kLeftToeBase)).norm();
  }
  EXPECT_GT(toe_in, 0.05);
  EXPECT_LT(toe_out, 0.02 * toe_in);
  // Across the heel's lift the toe does not jump.
  EXPECT_LT((test::joint_position(output, 20, sk::kLeftToeBase) - test::joint_position(output, 19, sk::kLeftToeBase)).norm(),
            0.01);
}

TEST(Footfix, PinsTheFootOnARetargetedStream) {
  const Rig rig = builtin_avatar();
  const Motion sliding = sliding_motion();
  Motion input = retarget(sliding, rig).motion;
  FootfixReport report;
  const Motion output = footfix(input, &rig, exact(), report);
  EXPECT_GT(report.sliding_before, 0.05);
  // The ankle stands still; the toe turns with the foot about it, as the stream turns it.
  EXPECT_LT(report.sliding_after, 0.2 * report.sliding_before);
  const auto joint = [&](const Motion& m, int t, int k) { return test::joint_position(m, t, rig.points[k].joint); };
  Eigen::Vector3d pinned = Eigen::Vector3d::Zero();
  for (int t = 10; t < 30; ++t) pinned += joint(input, t, sk::kLeftFoot) / 20.0;
  int reached = 0;
  for (int t = 10; t < 30; ++t) {
    const double reach = (joint(input, t, sk::kLeftLeg) - joint(input, t, sk::kLeftUpLeg)).norm() +
                         (joint(input, t, sk::kLeftFoot) - joint(input, t, sk::kLeftLeg)).norm();
    if ((pinned - joint(input, t, sk::kLeftUpLeg)).norm() > reach - 1e-6) continue;
    ++reached;
    EXPECT_LT((joint(output, t, sk::kLeftFoot) - pinned).norm(), 1e-5) << "frame " << t;
  }
  EXPECT_GE(reached, 10);
  for (int t = 0; t < 50; ++t)
    for (int j = 1; j < rig.num_joints(); ++j) {
      EXPECT_NEAR(bone(output, t, j, rig.skeleton.parents[j]), rig.skeleton.offsets[j].norm(), 1e-5);
      EXPECT_NEAR(output.rotations.row(t).segment<4>(4 * j).norm(), 1.0f, 1e-5f);
    }
}

TEST(Footfix, SoftReachEasesOnlyWhatItCorrects) {
  // The test motion's legs are nearly straight, so its pinned ankle is within the soft
  // reach: eased toward the hip, a little short of its place, and nothing else moves.
  const Motion input = sliding_motion();
  FootfixReport soft_report, exact_report;
  const Motion soft =
      footfix(input, nullptr, FootfixOptions{.floor_height = 0.0, .knee_smoothing_hz = 0.0}, soft_report);
  const Motion pinned = footfix(input, nullptr, exact(), exact_report);
  EXPECT_LT(soft_report.sliding_after, 0.2 * soft_report.sliding_before);
  for (int t = 10; t < 30; ++t)
    EXPECT_LT((test::joint_position(soft, t, sk::kLeftFoot) - test::joint_position(pinned, t, sk::kLeftFoot)).norm(),
              FootfixOptions{}.soft_reach)
        << "frame " << t;
  for (const int t : {0, 2, 40, 49})
    for (const int k : {sk::kLeftLeg, sk::kLeftFoot, sk::kLeftToeBase, sk::kRightLeg, sk::kRightFoot, sk::kRightToeBase})
      EXPECT_EQ(test::joint_position(soft, t, k), test::joint_position(input, t, k)) << "frame " << t << " joint " << k;
}

TEST(Footfix, AStanceGrowsOverTheFramesOnTheFloorNextToIt) {
  // The left foot stands in frames 10 to 29 by the stream; before and after, it moves on.
  // Lifted above the floor from frame 35 on, and kept on it before frame 10.
  Motion input = sliding_motion();
  for (int t = 35; t < 50; ++t)
    for (const int k : {sk::kLeftFoot, sk::kLeftToeBase}) input.positions(t, 3 * k + 1) += 0.05f;
  FootfixReport report, off_report;
  const Motion grown = footfix(input, nullptr, FootfixOptions{}, report);
  const Motion off = footfix(input, nullptr, FootfixOptions{.floor_height = 0.0}, off_report);
  const FrameFlags& flags = grown.contacts->flags;
  const FrameFlags floor = detect_contacts(input.positions.cast<double>(), input.fps,
                                           ContactOptions{.max_speed = 1e9, .max_height = kFloorHeight});
  EXPECT_EQ(off.contacts->flags, input.contacts->flags);
  for (int t = 0; t < 50; ++t) {
    const bool stream = t >= 10 && t < 30;
    const bool on_floor = floor(t, 0) || floor(t, 1);
    if (stream) EXPECT_TRUE(flags(t, 0) && flags(t, 1)) << t;
    // Grown only over frames on the floor, and never past the lifted foot.
    if (!stream && (flags(t, 0) || flags(t, 1))) EXPECT_TRUE(on_floor) << t;
    if (t >= 35) EXPECT_FALSE(flags(t, 0) || flags(t, 1)) << t;
    EXPECT_FALSE(flags(t, 2) || flags(t, 3)) << t;  // the right foot has no stance to grow
  }
  EXPECT_TRUE(flags(0, 0) || flags(0, 1));  // on the floor all the way from the start
  // The foot that slid on the floor before the stance stands there now.
  double before = 0, after = 0;
  for (int t = 1; t < 10; ++t) {
    before += (test::joint_position(off, t, sk::kLeftFoot) - test::joint_position(off, t - 1, sk::kLeftFoot)).norm();
    after += (test::joint_position(grown, t, sk::kLeftFoot) - test::joint_position(grown, t - 1, sk::kLeftFoot)).norm();
  }
  EXPECT_LT(after, 0.2 * before);
}

TEST(Footfix, TheKneesMovesAreLowPassed) {
  // The hips shake a little while the left foot stands (frames 10 to 29): pinned exactly,
  // the nearly straight leg's knee shakes more; low-passed, less, its ankle near its pin.
  Motion input = sliding_motion();
  for (int t = 0; t < 50; ++t)
    for (int k = 0; k < sk::kNumJoints; ++k)
      if (k != sk::kLeftFoot && k != sk::kLeftToeBase && k != sk::kLeftLeg)
        input.positions(t, 3 * k + 1) += (t % 2 ? 0.004f : -0.004f);
  FootfixOptions smooth = exact();
  smooth.knee_smoothing_hz = FootfixOptions{}.knee_smoothing_hz;
  FootfixReport report, exact_report;
  const Motion smoothed = footfix(input, nullptr, smooth, report);
  const Motion pinned = footfix(input, nullptr, exact(), exact_report);
  const auto shake = [](const Motion& m) {
    double sum = 0.0;
    for (int t = 13; t < 27; ++t)
      sum += (test::joint_position(m, t + 1, sk::kLeftLeg) - 2 * test::joint_position(m, t, sk::kLeftLeg) +
              test::joint_position(m, t - 1, sk::kLeftLeg)).norm();
    return sum;
  };
  EXPECT_LT(shake(smoothed), 0.7 * shake(pinned));
  for (int t = 10; t < 30; ++t) {
    EXPECT_LT((test::joint_position(smoothed, t, sk::kLeftFoot) - test::joint_position(pinned, t, sk::kLeftFoot)).norm(),
              0.005) << t;
    for (const int k : {sk::kLeftLeg, sk::kLeftFoot, sk::kLeftToeBase})
      EXPECT_NEAR(bone(smoothed, t, k, sk::kParents[k]), bone(input, t, k, sk::kParents[k]), 1e-5);
  }
  // Beyond the blend and the filter's 0.2 s (frames 29 + 5 + 6), nothing moves.
  for (int t = 41; t < 50; ++t)
    EXPECT_EQ(test::joint_position(smoothed, t, sk::kLeftLeg), test::joint_position(input, t, sk::kLeftLeg)) << t;
}

TEST(Footfix, HandFilterSmoothsJitter) {
  Motion input = test::posed_motion(builtin_avatar(), 40, 0.2, 4);
  for (int t = 0; t < 40; ++t) input.positions(t, 3 * sk::kLeftHand + 1) += (t % 2 ? 0.01f : -0.01f);
  FootfixReport report;
  const Motion output = footfix(input, nullptr, FootfixOptions{}, report);
  const auto jitter = [](const Motion& m) {
    double sum = 0.0;
    for (int t = 1; t + 1 < 40; ++t)
      sum += (test::joint_position(m, t + 1, sk::kLeftHand) - 2 * test::joint_position(m, t, sk::kLeftHand) +
              test::joint_position(m, t - 1, sk::kLeftHand)).norm();
    return sum;
  };
  EXPECT_LT(jitter(output), 0.5 * jitter(input));
  for (int t = 0; t < 40; ++t)
    EXPECT_NEAR(bone(output, t, sk::kLeftHand, sk::kLeftForeArm), bone(input, t, sk::kLeftHand, sk::kLeftForeArm), 1e-5);
}

TEST(Footfix, RejectsStreamsItCannotWorkOn) {
  Motion input = sliding_motion();
  FootfixReport report;
  input.fps = 0;
  EXPECT_THROW(footfix(input, nullptr, FootfixOptions{}, report), InputError);
  input.fps = 30;
  input.positions = FrameMatrix::Zero(50, 30);
  input.contacts.reset();
  EXPECT_THROW(footfix(input, nullptr, FootfixOptions{}, report), InputError);
  const Rig rig = builtin_avatar();
  EXPECT_THROW(footfix(sliding_motion(), &rig, FootfixOptions{}, report), InputError);  // no rotations
}

}  // namespace
}  // namespace svr
