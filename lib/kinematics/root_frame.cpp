#include "kinematics/root_frame.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "core/conventions.h"
#include "kinematics/skeleton21.h"

namespace svr {

namespace sk = skeleton21;

namespace {

Eigen::Vector3d joint(const Poses& world, Eigen::Index frame, int j) {
  return world.row(frame).segment<3>(3 * j).transpose();
}

}  // namespace

Poses gaussian_smooth(const Poses& values, double sigma_frames) {
  if (sigma_frames <= 0.0 || values.rows() < 2) return values;
  const int radius = static_cast<int>(std::ceil(4.0 * sigma_frames));
  std::vector<double> kernel(2 * radius + 1);
  double total = 0.0;
  for (int k = -radius; k <= radius; ++k)
    total += kernel[k + radius] = std::exp(-0.5 * k * k / (sigma_frames * sigma_frames));
  for (double& w : kernel) w /= total;
  const Eigen::Index frames = values.rows();
  Poses smoothed = Poses::Zero(frames, values.cols());
  // The values padded by `radius` rows at each end, mirrored through the end value
  // (2 v_0 - v_d), which keeps a straight, steady motion straight and steady up to the ends;
  // a kernel longer than the motion reflects again at the other end, from rows padded before.
  Poses padded(frames + 2 * radius, values.cols());
  padded.middleRows(radius, frames) = values;
  for (Eigen::Index d = 1; d <= radius; ++d) {
    padded.row(radius - d) = 2.0 * values.row(0) - padded.row(radius + d);
    padded.row(radius + frames - 1 + d) = 2.0 * values.row(frames - 1) - padded.row(radius + frames - 1 - d);
  }
  for (Eigen::Index t = 0; t < frames; ++t)
    for (int k = 0; k <= 2 * radius; ++k) smoothed.row(t) += kernel[k] * padded.row(t + k);
  return smoothed;
}

double floor_height(const Poses& world) {
  if (world.rows() == 0) return 0.0;
  // Each toe's 5% height quantile is where it stands; some captures (Xia) plant one toe
  // a few centimetres above the other, so the floor goes between the two.
  double sum = 0.0;
  for (int toe : {sk::kLeftToeBase, sk::kRightToeBase}) {
    std::vector<double> heights(world.rows());
    for (Eigen::Index t = 0; t < world.rows(); ++t) heights[t] = world(t, 3 * toe + 1);
    const auto at = heights.begin() + static_cast<long>(0.05 * static_cast<double>(heights.size() - 1));
    std::nth_element(heights.begin(), at, heights.end());
    sum += *at;
  }
  return 0.5 * sum;
}

Poses root_trajectory(const Poses& world, double fps, const RootFrameOptions& options) {
  const Eigen::Index frames = world.rows();
  Poses ground(frames, 2), facing(frames, 2);
  for (Eigen::Index t = 0; t < frames; ++t) {
    const Eigen::Vector3d hips = joint(world, t, sk::kHips);
    ground.row(t) << hips.x(), hips.z();
    const Eigen::Vector3d across = joint(world, t, sk::kLeftUpLeg) - joint(world, t, sk::kRightUpLeg) +
                                   joint(world, t, sk::kLeftArm) - joint(world, t, sk::kRightArm);
    // forward = across x up, so that with left = +x the character faces +z.
    const Eigen::Vector3d forward = across.cross(Eigen::Vector3d::UnitY());
    facing.row(t) << forward.x(), forward.z();
  }
  ground = gaussian_smooth(ground, options.position_sigma_seconds * fps);
  facing = gaussian_smooth(facing, options.facing_sigma_seconds * fps);
  Poses root(frames, 3);
  for (Eigen::Index t = 0; t < frames; ++t)
    root.row(t) << ground(t, 0), ground(t, 1), std::atan2(facing(t, 0), facing(t, 1));
  return root;
}

Poses displacements_from_root(const Poses& root) {
  Poses d = Poses::Zero(root.rows(), 3);
  for (Eigen::Index t = 1; t < root.rows(); ++t) {
    const double yaw = root(t - 1, 2);
    const double wx = root(t, 0) - root(t - 1, 0), wz = root(t, 1) - root(t - 1, 1);
    // R_y(-yaw) applied to (wx, wz): local x = cos*wx - sin*wz, local z = sin*wx + cos*wz.
    d(t, 0) = std::cos(yaw) * wx - std::sin(yaw) * wz;
    d(t, 1) = std::sin(yaw) * wx + std::cos(yaw) * wz;
    d(t, 2) = wrap_angle(root(t, 2) - yaw);
  }
  return d;
}

Poses root_from_displacements(const Poses& displacements, const Eigen::Vector3d& first_root) {
  Poses root(displacements.rows(), 3);
  if (displacements.rows() == 0) return root;
  root.row(0) = first_root.transpose();
  for (Eigen::Index t = 1; t < displacements.rows(); ++t) {
    const double yaw = root(t - 1, 2), dx = displacements(t, 0), dz = displacements(t, 1);
    root(t, 0) = root(t - 1, 0) + std::cos(yaw) * dx + std::sin(yaw) * dz;
    root(t, 1) = root(t - 1, 1) - std::sin(yaw) * dx + std::cos(yaw) * dz;
    root(t, 2) = wrap_angle(yaw + displacements(t, 2));
  }
  return root;
}

Poses to_local_poses(const Poses& world, const Poses& root) {
  Poses local(world.rows(), world.cols());
  for (Eigen::Index t = 0; t < world.rows(); ++t) {
    const double c = std::cos(root(t, 2)), s = std::sin(root(t, 2));
    for (Eigen::Index j = 0; j < world.cols() / 3; ++j) {
      const double wx = world(t, 3 * j) - root(t, 0), wz = world(t, 3 * j + 2) - root(t, 1);
      local(t, 3 * j) = c * wx - s * wz;
      local(t, 3 * j + 1) = world(t, 3 * j + 1);
      local(t, 3 * j + 2) = s * wx + c * wz;
    }
  }
  return local;
}

Poses to_world_poses(const Poses& local, const Poses& root) {
  Poses world(local.rows(), local.cols());
  for (Eigen::Index t = 0; t < local.rows(); ++t) {
    const double c = std::cos(root(t, 2)), s = std::sin(root(t, 2));
    for (Eigen::Index j = 0; j < local.cols() / 3; ++j) {
      const double lx = local(t, 3 * j), lz = local(t, 3 * j + 2);
      world(t, 3 * j) = root(t, 0) + c * lx + s * lz;
      world(t, 3 * j + 1) = local(t, 3 * j + 1);
      world(t, 3 * j + 2) = root(t, 1) - s * lx + c * lz;
    }
  }
  return world;
}

}  // namespace svr
