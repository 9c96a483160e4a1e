#include "kinematics/low_pass.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace svr {

int low_pass_radius(double fps) {
  return std::max(1, static_cast<int>(std::lround(kLowPassRadiusSeconds * fps)));
}

std::vector<double> low_pass_kernel(double cutoff_hz, double fps) {
  if (!(fps > 0) || !(cutoff_hz >= 0) || cutoff_hz >= fps / 2)
    throw UsageError("a low-pass cutoff must be from 0 to under half the frame rate (" +
                     std::to_string(fps / 2) + " Hz)");
  if (cutoff_hz == 0) return {1.0};
  const int r = low_pass_radius(fps);
  const double f = cutoff_hz / fps;  // cycles per frame
  std::vector<double> kernel(2 * r + 1);
  double total = 0;
  for (int k = -r; k <= r; ++k) {
    const double x = 2 * M_PI * f * k;
    const double sinc = k == 0 ? 1.0 : std::sin(x) / x;
    const double phase = M_PI * k / (r + 1);
    const double blackman = 0.42 + 0.5 * std::cos(phase) + 0.08 * std::cos(2 * phase);
    total += kernel[size_t(k + r)] = sinc * blackman;
  }
  for (double& w : kernel) w /= total;
  return kernel;
}

FrameLowPass::FrameLowPass(double cutoff_hz, double fps)
    : kernel_(low_pass_kernel(cutoff_hz, fps)), radius_(static_cast<int>(kernel_.size() / 2)) {}

void FrameLowPass::history(const Eigen::RowVectorXd& row) {
  if (pushed_ > 0) throw std::logic_error("FrameLowPass: history after the first row");
  rows_.push_back(row);
  if (long(rows_.size()) > radius_) rows_.pop_front();
  earliest_ = first_ = -long(rows_.size());
}

Eigen::RowVectorXd FrameLowPass::value(long index) const {
  const long newest = first_ + long(rows_.size()) - 1;
  if (earliest_ == newest) return at(newest);
  // Mirrored through the end row, again through the other end for a clip shorter than
  // the kernel (a line stays that line); only after finish() does an output reach past
  // the newest row.
  if (index < earliest_) return 2 * at(earliest_) - value(2 * earliest_ - index);
  if (index > newest) return 2 * at(newest) - value(2 * newest - index);
  return at(index);
}

Eigen::RowVectorXd FrameLowPass::filtered(long index) const {
  Eigen::RowVectorXd sum = kernel_[size_t(radius_)] * at(index);
  for (int k = 1; k <= radius_; ++k)
    sum += kernel_[size_t(radius_ - k)] * value(index - k) + kernel_[size_t(radius_ + k)] * value(index + k);
  return sum;
}

std::vector<Eigen::RowVectorXd> FrameLowPass::push(const Eigen::RowVectorXd& row) {
  if (finished_) throw std::logic_error("FrameLowPass: a row after finish");
  rows_.push_back(row);
  ++pushed_;
  std::vector<Eigen::RowVectorXd> ready;
  while (next_ + radius_ < pushed_) {
    ready.push_back(filtered(next_));
    ++next_;
    // The rows no later output reads: before next_ - R, once no output mirrors the start.
    if (next_ - radius_ >= earliest_)
      while (first_ < next_ - radius_) {
        rows_.pop_front();
        ++first_;
      }
  }
  return ready;
}

std::vector<Eigen::RowVectorXd> FrameLowPass::finish() {
  finished_ = true;
  std::vector<Eigen::RowVectorXd> rest;
  for (; next_ < pushed_; ++next_) rest.push_back(filtered(next_));
  return rest;
}

Poses low_pass(const Poses& rows, double cutoff_hz, double fps, const Poses& history) {
  FrameLowPass filter(cutoff_hz, fps);
  for (Eigen::Index t = 0; t < history.rows(); ++t) filter.history(history.row(t));
  Poses out(rows.rows(), rows.cols());
  Eigen::Index t = 0;
  auto take = [&](const std::vector<Eigen::RowVectorXd>& ready) {
    for (const Eigen::RowVectorXd& row : ready) out.row(t++) = row;
  };
  for (Eigen::Index i = 0; i < rows.rows(); ++i) take(filter.push(rows.row(i)));
  take(filter.finish());
  return out;
}

}  // namespace svr
