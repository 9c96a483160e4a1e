// A zero-phase low-pass filter over frames, for generated motion's sampling noise.
//
// The kernel is a windowed sinc: cutoff f_c (Hz) at frame rate fps, 2 R + 1 taps (R =
// low_pass_radius(fps), 0.2 s of frames), Blackman window, normalised to a gain of 1 at
// 0 Hz, symmetric, so that the filter shifts nothing in time. At 30 fps and 8 Hz its gain
// is 1.00 at 2 Hz, 0.98 at 4, 0.84 at 6, 0.50 at 8, 0.16 at 10 and 0.02 at 12 Hz.
//
// It runs as frames come (FrameLowPass): output row t is ready once row t + R is in, so a
// stream is R frames late. Beyond the first row given (history or not) and beyond the
// last, the rows are mirrored through the end row (2 v_0 - v_k), which keeps a steady,
// straight motion as it is up to the ends (a clip shorter than the kernel is mirrored
// again at its other end). Filtering a whole clip (low_pass) gives the same bytes as
// streaming it.
#pragma once

#include <deque>
#include <vector>

#include "kinematics/root_frame.h"

namespace svr {

inline constexpr double kLowPassRadiusSeconds = 0.2;

// R: the frames nearest to 0.2 s, at least 1 (6 at 30 fps).
int low_pass_radius(double fps);

// The 2 R + 1 taps for a cutoff in (0, fps / 2); cutoff 0: the single tap 1.
std::vector<double> low_pass_kernel(double cutoff_hz, double fps);

class FrameLowPass {
 public:
  // cutoff 0: every row comes out as it went in, at once.
  FrameLowPass(double cutoff_hz, double fps);
  // A row before the first one filtered (a warm-up frame): it is read, never output. Only
  // before the first push; the last R given count.
  void history(const Eigen::RowVectorXd& row);
  // The next row; returns the rows made ready, in order.
  std::vector<Eigen::RowVectorXd> push(const Eigen::RowVectorXd& row);
  // No more rows: returns the rest.
  std::vector<Eigen::RowVectorXd> finish();

 private:
  Eigen::RowVectorXd value(long index) const;  // mirrored beyond the ends
  Eigen::RowVectorXd filtered(long index) const;
  const Eigen::RowVectorXd& at(long index) const { return rows_[size_t(index - first_)]; }

  std::vector<double> kernel_;
  int radius_;
  std::deque<Eigen::RowVectorXd> rows_;  // rows first_ .. first_ + size - 1
  long first_ = 0;     // index of rows_.front(); history rows have negative indices
  long earliest_ = 0;  // index of the first row ever given
  long next_ = 0;      // next row to output
  long pushed_ = 0;    // rows pushed (indices 0 .. pushed_ - 1)
  bool finished_ = false;
};

// A whole clip filtered, with `history` (rows before it, oldest first) read as
// FrameLowPass::history.
Poses low_pass(const Poses& rows, double cutoff_hz, double fps, const Poses& history = Poses());

}  // namespace svr
