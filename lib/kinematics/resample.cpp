#include "kinematics/resample.h"

#include <cmath>

namespace svr {

namespace {

// BVH files round their frame time (Xia: 0.008333 s for 120 fps), so a ratio within 0.1%
// of an integer is taken as that integer; 0 when it is not one.
Eigen::Index integer_ratio(double from_fps, double to_fps) {
  const double ratio = from_fps / to_fps;
  const double nearest = std::round(ratio);
  return nearest >= 1.0 && std::abs(ratio - nearest) < 1e-3 * nearest ? static_cast<Eigen::Index>(nearest) : 0;
}

}  // namespace

Eigen::Index resampled_frame_count(Eigen::Index num_frames, double from_fps, double to_fps) {
  if (num_frames <= 0) return 0;
  if (const Eigen::Index k = integer_ratio(from_fps, to_fps)) return (num_frames - 1) / k + 1;
  const double duration = static_cast<double>(num_frames - 1) / from_fps;
  return static_cast<Eigen::Index>(std::floor(duration * to_fps + 1e-6)) + 1;
}

Poses resample(const Poses& values, double from_fps, double to_fps) {
  const Eigen::Index frames = resampled_frame_count(values.rows(), from_fps, to_fps);
  Poses out(frames, values.cols());
  const double ratio = from_fps / to_fps;
  const Eigen::Index step = integer_ratio(from_fps, to_fps);
  for (Eigen::Index t = 0; t < frames; ++t) {
    if (step) {
      out.row(t) = values.row(t * step);
      continue;
    }
    const double source = static_cast<double>(t) * ratio;
    const Eigen::Index before = std::min<Eigen::Index>(static_cast<Eigen::Index>(source),
                                                       values.rows() - 1);
    const Eigen::Index after = std::min<Eigen::Index>(before + 1, values.rows() - 1);
    const double weight = source - static_cast<double>(before);
    out.row(t) = (1.0 - weight) * values.row(before) + weight * values.row(after);
  }
  return out;
}

}  // namespace svr
