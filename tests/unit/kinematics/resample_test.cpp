#include "kinematics/resample.h"

#include <gtest/gtest.h>

namespace svr {
namespace {

Poses ramp(int frames) {
  Poses values(frames, 2);
  for (int t = 0; t < frames; ++t) values.row(t) << t, -2.0 * t;
  return values;
}

TEST(Resample, IntegerRatioKeepsEveryKthFrame) {
  const Poses out = resample(ramp(9), 120.0, 30.0);
  ASSERT_EQ(out.rows(), 3);
  EXPECT_EQ(out(2, 0), 8.0);
  EXPECT_EQ(resampled_frame_count(360, 120.0, 30.0), 90);
  EXPECT_EQ(resampled_frame_count(361, 120.0, 30.0), 91);
}

TEST(Resample, RoundedBvhFrameTimesCountAsExact) {
  // Xia writes 0.008333 s (120.005 fps), Bandai-Namco 0.0333333 s (30.00003 fps).
  EXPECT_EQ(resampled_frame_count(360, 1.0 / 0.008333, 30.0), 90);
  EXPECT_EQ(resample(ramp(331), 1.0 / 0.0333333, 30.0), ramp(331));
}

TEST(Resample, OtherRatiosInterpolate) {
  const Poses out = resample(ramp(11), 50.0, 20.0);  // every 2.5 frames
  ASSERT_EQ(out.rows(), 5);
  EXPECT_DOUBLE_EQ(out(1, 0), 2.5);
  EXPECT_DOUBLE_EQ(out(4, 1), -20.0);
  EXPECT_EQ(resample(ramp(4), 30.0, 60.0).rows(), 7);  // upsampling
  EXPECT_EQ(resample(Poses(0, 2), 120.0, 30.0).rows(), 0);
}

}  // namespace
}  // namespace svr
