#include "kinematics/forward_kinematics.h"

#include <string>

#include "core/error.h"

namespace svr {

void JointTransforms::resize(int num_joints) {
  rotations.resize(static_cast<size_t>(num_joints));
  translations.resize(static_cast<size_t>(num_joints));
}

void check_topological_order(const std::vector<int>& parents) {
  for (size_t j = 0; j < parents.size(); ++j) {
    const int parent = parents[j];
    if (parent < -1 || parent >= static_cast<int>(j))
      throw InputError("joint " + std::to_string(j) + " has parent " + std::to_string(parent) +
                           "; expected -1 (a root) or an earlier joint (topological order)",
                       "parents[" + std::to_string(j) + "]");
  }
}

void forward_kinematics(const std::vector<int>& parents, const JointTransforms& local,
                        JointTransforms& world) {
  if (local.rotations.size() != parents.size() || local.translations.size() != parents.size())
    throw InputError("forward kinematics got " + std::to_string(parents.size()) + " parents, " +
                         std::to_string(local.rotations.size()) + " rotations and " +
                         std::to_string(local.translations.size()) +
                         " translations; they must match",
                     "forward_kinematics");
  check_topological_order(parents);
  world.resize(static_cast<int>(parents.size()));
  for (size_t j = 0; j < parents.size(); ++j) {
    const int parent = parents[j];
    if (parent < 0) {
      world.rotations[j] = local.rotations[j];
      world.translations[j] = local.translations[j];
    } else {
      world.rotations[j] = world.rotations[parent] * local.rotations[j];
      world.translations[j] =
          world.rotations[parent] * local.translations[j] + world.translations[parent];
    }
  }
}

}  // namespace svr
