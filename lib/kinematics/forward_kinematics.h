// Forward kinematics of a joint tree given in topological order: parents[j] < j, roots
// (parents[j] = -1) take their local transform as their world transform. Units are the
// caller's: translations in any length unit, rotations as unit quaternions.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace svr {

// Per joint, a rigid transform: x_outer = rotation * x_inner + translation. For local
// transforms the outer frame is the parent's; for world transforms it is the world's, and
// the translation is the joint's world position.
struct JointTransforms {
  std::vector<Eigen::Quaterniond> rotations;
  std::vector<Eigen::Vector3d> translations;

  int num_joints() const { return static_cast<int>(rotations.size()); }
  void resize(int num_joints);  // keeps capacity, so that reuse does not allocate
};

// Throws InputError unless -1 <= parents[j] < j for every j.
void check_topological_order(const std::vector<int>& parents);

// world = the world transforms of every joint:
//   world.rotations[j]    = world.rotations[p] * local.rotations[j]
//   world.translations[j] = world.rotations[p] * local.translations[j] + world.translations[p]
// with p = parents[j]. Throws InputError when the sizes differ or the order is not
// topological. Does not allocate when `world` already has room for the joints.
void forward_kinematics(const std::vector<int>& parents, const JointTransforms& local,
                        JointTransforms& world);

// A point given in joint j's frame, in world coordinates.
inline Eigen::Vector3d world_point(const JointTransforms& world, int joint,
                                   const Eigen::Vector3d& point_in_joint) {
  return world.rotations[joint] * point_in_joint + world.translations[joint];
}

}  // namespace svr
