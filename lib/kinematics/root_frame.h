// The root frame on the floor, displacements and root-local poses (conventions in
// core/conventions.h). All functions take per-frame joint positions of the 21-joint
// skeleton (kinematics/skeleton21.h): a frames x 63 row-major matrix, metres, y up.
#pragma once

#include <Eigen/Core>

namespace svr {

using Poses = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct RootFrameOptions {
  // Gaussian smoothing of the hips' floor projection and of the facing direction, in
  // seconds (standard deviation): long enough that the sway of each step (the hips surge
  // at the step rate and turn at the stride rate) stays in the pose and the displacements
  // carry the path alone, as a designed path's do (kinematics/velocity_design.h).
  double position_sigma_seconds = 0.3;
  double facing_sigma_seconds = 0.5;
};

// Height of the floor under a motion: the mean of the two toes' 5% height quantiles over
// the frames. Importers subtract it so that the floor is y = 0.
double floor_height(const Poses& world);

// Facing direction per frame: the across vector (left minus right hip, plus left minus
// right upper arm), crossed with up, smoothed, as a yaw angle. Returns frames x 3 root
// rows (x, z, yaw): the smoothed projection of the hips onto the floor, and the heading.
Poses root_trajectory(const Poses& world, double fps, const RootFrameOptions& options = {});

// d_t = (dx, dz, dyaw) from a root trajectory (frames x 3); d_0 = 0.
Poses displacements_from_root(const Poses& root);
// The inverse: integrates displacements from the root of frame 0.
Poses root_from_displacements(const Poses& displacements, const Eigen::Vector3d& first_root);

// World positions <-> root-local poses (x, z turned by -yaw about the root, y kept).
Poses to_local_poses(const Poses& world, const Poses& root);
Poses to_world_poses(const Poses& local, const Poses& root);

// Gaussian filter along frames, each column on its own, the values beyond each end mirrored
// through the end value (2 v_0 - v_k), so that a steady linear motion is kept as it is up to
// the ends. sigma in frames; sigma <= 0 returns the input.
Poses gaussian_smooth(const Poses& values, double sigma_frames);

}  // namespace svr
