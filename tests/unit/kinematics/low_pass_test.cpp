#include "kinematics/low_pass.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace svr {
namespace {

constexpr double kFps = 30.0;
const int kRadius = low_pass_radius(kFps);

double gain(const std::vector<double>& kernel, double hz) {
  const int r = static_cast<int>(kernel.size() / 2);
  double sum = 0;
  for (int k = -r; k <= r; ++k) sum += kernel[size_t(k + r)] * std::cos(2 * M_PI * hz / kFps * k);
  return sum;
}

Poses wave(int frames, double hz) {
  Poses values(frames, 2);
  for (int t = 0; t < frames; ++t) values.row(t) << std::sin(2 * M_PI * hz * t / kFps), 0.5 * t - 1.0;
  return values;
}

TEST(LowPass, KeepsTheGaitsFrequenciesAndCutsTheSamplingNoise) {
  const std::vector<double> kernel = low_pass_kernel(8, kFps);
  ASSERT_EQ(kernel.size(), size_t(2 * kRadius + 1));
  EXPECT_NEAR(gain(kernel, 0), 1.0, 1e-12);
  EXPECT_GT(gain(kernel, 2), 0.995);
  EXPECT_GT(gain(kernel, 4), 0.97);
  EXPECT_NEAR(gain(kernel, 8), 0.5, 0.02);
  EXPECT_LT(std::abs(gain(kernel, 12)), 0.03);
  EXPECT_LT(std::abs(gain(kernel, 15)), 0.01);
  for (int k = 0; k < kRadius; ++k) EXPECT_DOUBLE_EQ(kernel[size_t(k)], kernel[kernel.size() - 1 - size_t(k)]);
}

TEST(LowPass, ASteadyStraightMotionPassesUpToBothEnds) {
  Poses ramp = wave(40, 0);
  const Poses out = low_pass(ramp, 8, kFps);
  EXPECT_LT((out - ramp).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(LowPass, ASlowWavePassesAndAFastOneIsCut) {
  const Poses slow = wave(120, 1.5), fast = wave(120, 13);
  const Poses slow_out = low_pass(slow, 8, kFps), fast_out = low_pass(fast, 8, kFps);
  const Eigen::Index inner = 120 - 4 * kRadius;
  EXPECT_LT((slow_out - slow).middleRows(2 * kRadius, inner).cwiseAbs().maxCoeff(), 0.01);
  EXPECT_LT(fast_out.col(0).segment(2 * kRadius, inner).cwiseAbs().maxCoeff(), 0.02);
  EXPECT_LT((fast_out.col(1) - fast.col(1)).cwiseAbs().maxCoeff(), 1e-12);  // the line stays
}

TEST(LowPass, StreamingGivesTheWholeClipsRowsLateByTheRadius) {
  const Poses rows = wave(50, 5) + wave(50, 11), history = wave(3, 2);
  const Poses whole = low_pass(rows, 8, kFps, history);
  FrameLowPass filter(8, kFps);
  for (Eigen::Index t = 0; t < history.rows(); ++t) filter.history(history.row(t));
  Eigen::Index out = 0;
  for (Eigen::Index t = 0; t < rows.rows(); ++t) {
    const std::vector<Eigen::RowVectorXd> ready = filter.push(rows.row(t));
    ASSERT_EQ(long(ready.size()), t >= kRadius ? 1 : 0) << t;
    for (const Eigen::RowVectorXd& row : ready) EXPECT_EQ(row, whole.row(out++));
  }
  const std::vector<Eigen::RowVectorXd> rest = filter.finish();
  ASSERT_EQ(long(rest.size()), kRadius);
  for (const Eigen::RowVectorXd& row : rest) EXPECT_EQ(row, whole.row(out++));
  EXPECT_THROW(filter.push(rows.row(0)), std::logic_error);
}

TEST(LowPass, HistoryIsReadNotOutput) {
  const Poses all = wave(60, 7);
  const Poses with_history = low_pass(all.bottomRows(40), 8, kFps, all.topRows(20));
  const Poses whole = low_pass(all, 8, kFps);
  ASSERT_EQ(with_history.rows(), 40);
  // Only the last kRadius history rows are read: the same as filtering it all.
  EXPECT_LT((with_history - whole.bottomRows(40)).cwiseAbs().maxCoeff(), 1e-12);
  // Without it the start is mirrored instead, and differs.
  EXPECT_GT((low_pass(all.bottomRows(40), 8, kFps) - whole.bottomRows(40)).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(LowPass, ClipsShorterThanTheKernelKeepTheirLength) {
  for (int frames : {1, 2, 5}) {
    const Poses rows = wave(frames, 0);
    const Poses out = low_pass(rows, 8, kFps);
    ASSERT_EQ(out.rows(), frames);
    EXPECT_TRUE(out.allFinite());
    EXPECT_LT((out - rows).cwiseAbs().maxCoeff(), 1e-12) << frames;  // a line stays a line
  }
  EXPECT_EQ(low_pass(Poses(0, 2), 8, kFps).rows(), 0);
}

TEST(LowPass, CutoffZeroPassesEveryRowAtOnce) {
  const Poses rows = wave(10, 13);
  FrameLowPass filter(0, kFps);
  EXPECT_EQ(filter.push(rows.row(0)).size(), 1u);
  EXPECT_EQ(low_pass(rows, 0, kFps), rows);
}

TEST(LowPass, TheKernelSpansAFifthOfASecond) {
  EXPECT_EQ(kRadius, 6);
  EXPECT_EQ(low_pass_radius(120), 24);
  EXPECT_EQ(low_pass_radius(2), 1);
  // At 120 fps the same cutoff keeps the same gains.
  const std::vector<double> kernel = low_pass_kernel(8, 120);
  const int r = static_cast<int>(kernel.size() / 2);
  const auto gain = [&](double hz) {
    double sum = 0;
    for (int k = -r; k <= r; ++k) sum += kernel[size_t(k + r)] * std::cos(2 * M_PI * hz / 120 * k);
    return sum;
  };
  EXPECT_GT(gain(4), 0.96);
  EXPECT_NEAR(gain(8), 0.5, 0.02);
  EXPECT_LT(std::abs(gain(12)), 0.04);
}

TEST(LowPass, RejectsACutoffAtOrAboveHalfTheFrameRate) {
  EXPECT_THROW(low_pass_kernel(15, kFps), UsageError);
  EXPECT_THROW(low_pass_kernel(-1, kFps), UsageError);
  EXPECT_THROW(low_pass_kernel(NAN, kFps), UsageError);
}

}  // namespace
}  // namespace svr
