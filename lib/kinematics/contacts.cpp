#include "kinematics/contacts.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "kinematics/skeleton21.h"

namespace svr {

FrameFlags detect_contacts(const Poses& world, double fps, const ContactOptions& options) {
  const Eigen::Index frames = world.rows();
  FrameFlags flags = FrameFlags::Zero(frames, skeleton21::kFootJoints.size());
  if (frames < 2) return flags;
  const auto speed_at = [&](int column, Eigen::Index t, bool horizontal) {
    const Eigen::Index before = std::max<Eigen::Index>(t - 1, 0);
    const Eigen::Index after = std::min<Eigen::Index>(t + 1, frames - 1);
    Eigen::Vector3d step = (world.row(after).segment<3>(column) - world.row(before).segment<3>(column)).transpose();
    if (horizontal) step.y() = 0.0;
    return step.norm() * fps / static_cast<double>(after - before);
  };
  // What the body's speed adds to both speeds, per frame.
  std::vector<double> body(static_cast<size_t>(frames), 0.0);
  if (options.body_share > 0.0)
    for (Eigen::Index t = 0; t < frames; ++t)
      body[size_t(t)] = options.body_share * speed_at(3 * skeleton21::kHips, t, true);
  for (size_t k = 0; k < skeleton21::kFootJoints.size(); ++k) {
    const int column = 3 * skeleton21::kFootJoints[k];
    std::vector<double> heights;
    for (Eigen::Index t = 0; t < frames; ++t) heights.push_back(world(t, column + 1));
    const auto at = heights.begin() + static_cast<long>(0.05 * static_cast<double>(frames - 1));
    std::nth_element(heights.begin(), at, heights.end());
    const double standing = *at;
    const double hold = std::max(options.hold_speed, options.max_speed);
    std::vector<bool> planted(static_cast<size_t>(frames)), held(static_cast<size_t>(frames));
    for (Eigen::Index t = 0; t < frames; ++t) {
      const double speed = speed_at(column, t, false);
      const bool low = world(t, column + 1) - standing < options.max_height;
      planted[size_t(t)] = low && speed < options.max_speed + body[size_t(t)];
      held[size_t(t)] = low && speed < hold + body[size_t(t)];
    }
    // Each run of held frames is a contact when a frame of it is planted.
    for (Eigen::Index start = 0; start < frames;) {
      Eigen::Index end = start;
      bool any = false;
      while (end < frames && held[size_t(end)]) any = any || planted[size_t(end)], ++end;
      if (end == start) { ++start; continue; }
      if (any) flags.col(static_cast<Eigen::Index>(k)).segment(start, end - start).setOnes();
      start = end;
    }
  }
  return flags;
}

double foot_sliding(const Poses& world, const FrameFlags& flags, double fps, long* pairs) {
  double sum = 0.0;
  long count = 0;
  for (size_t k = 0; k < skeleton21::kFootJoints.size(); ++k) {
    const int column = 3 * skeleton21::kFootJoints[k];
    for (Eigen::Index t = 1; t < world.rows(); ++t) {
      if (!flags(t, static_cast<Eigen::Index>(k)) || !flags(t - 1, static_cast<Eigen::Index>(k))) continue;
      const double dx = world(t, column) - world(t - 1, column);
      const double dz = world(t, column + 2) - world(t - 1, column + 2);
      sum += std::hypot(dx, dz) * fps;
      ++count;
    }
  }
  if (pairs) *pairs = count;
  return count ? sum / static_cast<double>(count) : 0.0;
}

}  // namespace svr
