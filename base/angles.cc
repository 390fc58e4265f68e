#include "base/angles.h"

#include <cmath>

namespace uavfarm::base {

double WrapDeg180(double deg) {
  double w = std::fmod(deg, 360.0);  // Exact, in (-360, 360), with the sign of deg.
  // One correction at most; both are exact (Sterbenz: the operands are within a factor of 2).
  if (w <= -180.0) w += 360.0;
  if (w > 180.0) w -= 360.0;
  return w;
}

double WrapDeg360(double deg) {
  double w = std::fmod(deg, 360.0);
  if (w < 0) w += 360.0;
  if (w >= 360.0) w -= 360.0;  // A tiny negative w made w + 360 round to 360.
  return w;
}

}  // namespace uavfarm::base
