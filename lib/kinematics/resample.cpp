#include "kinematics/resample.h"

#include <cmath>

namespace svr {

Eigen::Index resampled_frame_count(Eigen::Index num_frames, double from_fps, double to_fps) {
  if (num_frames <= 0) return 0;
  const double duration = static_cast<double>(num_frames - 1) / from_fps;
  return static_cast<Eigen::Index>(std::floor(duration * to_fps + 1e-9)) + 1;
}

Poses resample(const Poses& values, double from_fps, double to_fps) {
  const Eigen::Index frames = resampled_frame_count(values.rows(), from_fps, to_fps);
  Poses out(frames, values.cols());
  const double ratio = from_fps / to_fps;
  const bool integer_ratio = std::abs(ratio - std::round(ratio)) < 1e-9;
  for (Eigen::Index t = 0; t < frames; ++t) {
    if (integer_ratio) {
      out.row(t) = values.row(t * static_cast<Eigen::Index>(std::round(ratio)));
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
