#include "character/two_bone_ik.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace svr {

Eigen::Vector3d two_bone_ik(const Eigen::Vector3d& root, const Eigen::Vector3d& middle,
                            const Eigen::Vector3d& end, const Eigen::Vector3d& target, bool* reached,
                            const Eigen::Vector3d* bend) {
  const double upper = (middle - root).norm(), lower = (end - middle).norm();
  const Eigen::Vector3d to_target = target - root;
  const double wanted = to_target.norm();
  // Keep a sliver of bend so that the bending plane stays defined.
  const double longest = (upper + lower) * (1.0 - 1e-9), shortest = std::abs(upper - lower) * (1.0 + 1e-9);
  const double distance = std::clamp(wanted, shortest, longest);
  if (reached) *reached = wanted <= longest && wanted >= shortest;
  const Eigen::Vector3d along = wanted > 1e-12 ? Eigen::Vector3d(to_target / wanted)
                                               : Eigen::Vector3d((end - root).normalized());
  // The bending side: `bend`, or the middle joint's offset, across the root-target line.
  const Eigen::Vector3d side = bend ? *bend : Eigen::Vector3d(middle - root);
  Eigen::Vector3d across = side - side.dot(along) * along;
  if (across.norm() < 1e-9 * (bend ? side.norm() : std::max(upper, 1e-9))) {
    across = (end - root).cross(along).cross(along);  // any direction across the line
    if (across.norm() < 1e-12) across = along.unitOrthogonal();
  }
  across.normalize();
  const double cos_angle = std::clamp((upper * upper + distance * distance - lower * lower) /
                                          (2.0 * upper * std::max(distance, 1e-12)),
                                      -1.0, 1.0);
  return root + upper * (cos_angle * along + std::sqrt(1.0 - cos_angle * cos_angle) * across);
}

}  // namespace svr
