#include "core/conventions.h"

#include <cmath>

namespace svr {

double wrap_angle(double radians) {
  double wrapped = std::remainder(radians, 2.0 * kPi);  // in [-pi, pi]
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  return wrapped;
}

}  // namespace svr
