#include "kinematics/gait_clock.h"

#include <gtest/gtest.h>

#include <cmath>

namespace svr {
namespace {

constexpr double kFps = 30.0;

// Contacts (left ankle, left toe, right ankle, right toe) of a gait whose feet each stand
// for `stance` frames, one after the other, with `flight` frames in the air between them;
// the left foot stands first.
FrameFlags gait(int frames, int stance, int flight) {
  FrameFlags flags = FrameFlags::Zero(frames, 4);
  for (int t = 0; t < frames; ++t) {
    const int in_step = t % (2 * (stance + flight));
    if (in_step < stance) flags.row(t) << 1, 1, 0, 0;
    else if (in_step >= stance + flight && in_step < 2 * stance + flight) flags.row(t) << 0, 0, 1, 1;
  }
  return flags;
}

double phase_at(const Poses& clock, int t) { return clock_phase(clock.row(t)); }

TEST(GaitClock, AWalkAdvancesHalfACycleAStep) {
  // Steps of 20 frames: the right foot takes over at 20, 60, ...; the left at 40, 80, ...
  const Poses clock = gait_clock(gait(120, 20, 0), kFps);
  for (int t = 0; t < 120; ++t) EXPECT_TRUE(clock_runs(clock.row(t))) << t;
  EXPECT_NEAR(std::remainder(phase_at(clock, 20) - M_PI, 2 * M_PI), 0.0, 1e-9);
  EXPECT_NEAR(std::remainder(phase_at(clock, 40), 2 * M_PI), 0.0, 1e-9);
  EXPECT_NEAR(std::remainder(phase_at(clock, 50) - M_PI / 2, 2 * M_PI), 0.0, 1e-9);  // half way to pi
  // Before the first event, the clock runs back at the first step's rate.
  EXPECT_NEAR(std::remainder(phase_at(clock, 10) - M_PI / 2, 2 * M_PI), 0.0, 1e-9);
}

TEST(GaitClock, ARunsFlightIsHalfwayBetweenLiftOffAndTouchdown) {
  // Stance 8 frames, flight 4: the left lifts off at 8, the right touches down at 12; the
  // event is at 10, the next (right off at 20, left on at 24) at 22.
  const Poses clock = gait_clock(gait(96, 8, 4), kFps);
  EXPECT_NEAR(std::remainder(phase_at(clock, 10) - M_PI, 2 * M_PI), 0.0, 1e-9);
  EXPECT_NEAR(std::remainder(phase_at(clock, 22), 2 * M_PI), 0.0, 1e-9);
  EXPECT_NEAR(std::remainder(phase_at(clock, 16) - 3 * M_PI / 2, 2 * M_PI), 0.0, 1e-9);
}

TEST(GaitClock, StandingHasNoCycle) {
  EXPECT_TRUE(gait_clock(FrameFlags::Ones(60, 4), kFps).isZero());
  EXPECT_TRUE(gait_clock(FrameFlags::Zero(60, 4), kFps).isZero());
  // Two steps 2 s apart are not a cycle: the frames between them have none.
  FrameFlags pause = FrameFlags::Zero(120, 4);
  pause.block(10, 0, 50, 2).setOnes();
  pause.block(70, 2, 50, 2).setOnes();
  const Poses clock = gait_clock(pause, kFps);
  EXPECT_FALSE(clock_runs(clock.row(40)));
}

TEST(ClockFeatures, HarmonicsOfThePhaseScaledByTheClocksSize) {
  Poses clock(2, 2);
  clock << 0.5 * std::sin(0.3), 0.5 * std::cos(0.3), 0, 0;
  const Poses f = clock_features(clock);
  ASSERT_EQ(f.cols(), kClockFeatures);
  for (int k = 1; k <= kClockHarmonics; ++k) {
    EXPECT_NEAR(f(0, 2 * k - 2), 0.5 * std::sin(k * 0.3), 1e-12);
    EXPECT_NEAR(f(0, 2 * k - 1), 0.5 * std::cos(k * 0.3), 1e-12);
  }
  EXPECT_TRUE(f.row(1).isZero());
}

TEST(DesignedClock, StepsAtTheCadenceAndStopsWhereTheMotionStands) {
  GaitCadence cadence{Eigen::MatrixXd::Constant(1, 1, 0.1), Eigen::MatrixXd::Constant(1, 1, 1.5)};
  Poses displacements = Poses::Zero(30, 3);
  displacements.topRows(10).col(1).setConstant(1.5 / kFps);   // the cadence's speed
  displacements.middleRows(10, 10).col(1).setConstant(3.0 / kFps);  // twice as fast
  const std::vector<Eigen::Index> labels(30, 0);
  const Poses clock = designed_clock(cadence, displacements, labels, labels, kFps, 1.0);
  EXPECT_NEAR(phase_at(clock, 0), 1.1, 1e-9);
  EXPECT_NEAR(phase_at(clock, 9), 2.0, 1e-9);
  EXPECT_NEAR(phase_at(clock, 10), 2.12, 1e-9);  // at most 1.2 times the rate
  EXPECT_NEAR(clock.row(5).norm(), 1.0, 1e-12);
  EXPECT_TRUE(clock.bottomRows(10).isZero());
  // No cadence measured for the pair: no clock.
  cadence.rate.setZero();
  EXPECT_TRUE(designed_clock(cadence, displacements, labels, labels, kFps, 0.0).isZero());
}

TEST(MeasureCadence, TheMedianClipsRateAndSpeedOfEachPair) {
  Dataset d;
  d.fps = kFps;
  d.style_names = {"old"};
  d.content_names = {"walk"};
  d.contacts = FrameFlags::Zero(240, 4);
  d.contacts.topRows(120) = gait(120, 20, 0);
  d.contacts.bottomRows(120) = gait(120, 10, 0);  // a test clip: not counted
  d.displacements = Poses::Zero(240, 3);
  d.displacements.col(1).setConstant(1.2 / kFps);
  d.clips.push_back({"a", 0, 0, false, Augmentation::none, 0, 120});
  d.clips.push_back({"b", 0, 0, true, Augmentation::none, 120, 120});
  const GaitCadence c = measure_cadence(d);
  EXPECT_NEAR(c.rate(0, 0), M_PI / 20, 1e-9);
  EXPECT_NEAR(c.speed(0, 0), 1.2, 1e-9);
}

// One neutral run training clip of these contacts, at 1.5 m/s: a run of stance 8 and flight
// 4 frames (a cycle of 24), cut out from frame 10 for `frames` frames, so that it starts in a
// flight and ends in one.
Dataset cut_run(int frames) {
  Dataset d;
  d.fps = kFps;
  d.style_names = {"neutral"};
  d.content_names = {"run"};
  d.contacts = gait(10 + frames, 8, 4).bottomRows(frames);
  d.displacements = Poses::Zero(frames, 3);
  d.displacements.col(1).setConstant(1.5 / kFps);
  d.clips.push_back({"a", 0, 0, false, Augmentation::none, 0, frames});
  return d;
}

TEST(MeasureCadence, AShortClipsEndsDoNotShortenItsSteps) {
  // Clips of one run (a step every 12 frames), cut to start and end in a flight: the first
  // and last clock events lack the other foot's lift-off or touchdown, and counted as clock
  // events they would make the 24-frame clip step every 10 frames and the 60-frame one every
  // 11. One foot's touchdown to the other's, and lift-off to lift-off, give 12 in both.
  for (const int frames : {24, 60}) {
    const GaitCadence c = measure_cadence(cut_run(frames));
    EXPECT_NEAR(c.rate(0, 0), M_PI / 12, 1e-9) << frames;
    EXPECT_NEAR(c.speed(0, 0), 1.5, 1e-9) << frames;
  }
  // One touchdown and one lift-off, of one foot: no step to measure.
  EXPECT_EQ(measure_cadence(cut_run(14)).rate(0, 0), 0.0);
}

}  // namespace
}  // namespace svr
