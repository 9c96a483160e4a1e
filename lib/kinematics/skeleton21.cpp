#include "kinematics/skeleton21.h"

namespace svr::skeleton21 {

int find(std::string_view name) {
  for (int j = 0; j < kNumJoints; ++j)
    if (kJointNames[j] == name) return j;
  return -1;
}

}  // namespace svr::skeleton21
