// The rest-to-rest blends (quintic for the transfer, septic for the straight phases) and
// the duration of a quintic joint move.
#include <algorithm>
#include <cmath>

#include "cellsat/joint.hpp"

namespace cellsat {

double quintic_blend(double tau) {
  const double x = std::clamp(tau, 0.0, 1.0);
  return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}

double quintic_blend_d1(double tau) {
  const double x = std::clamp(tau, 0.0, 1.0);
  return 30.0 * x * x * (1.0 - x) * (1.0 - x);
}

double quintic_blend_d2(double tau) {
  const double x = std::clamp(tau, 0.0, 1.0);
  return 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x);
}

double septic_blend(double tau) {
  const double x = std::clamp(tau, 0.0, 1.0);
  return x * x * x * x * (35.0 + x * (-84.0 + x * (70.0 - 20.0 * x)));
}

double septic_blend_d1(double tau) {
  const double x = std::clamp(tau, 0.0, 1.0), y = 1.0 - x;
  return 140.0 * x * x * x * y * y * y;
}

double septic_blend_d2(double tau) {
  const double x = std::clamp(tau, 0.0, 1.0), y = 1.0 - x;
  return 420.0 * x * x * y * y * (1.0 - 2.0 * x);
}

double quintic_duration(const ArmModel& arm, const Joints& delta) {
  double t = 0.0;
  for (int j = 0; j < 5; ++j) {
    const double d = std::abs(delta[j]);
    if (d == 0.0) continue;
    t = std::max({t, kQuinticPeakSpeed * d / arm.max_speed, std::sqrt(kQuinticPeakAccel * d / arm.max_accel)});
  }
  return t;
}

}  // namespace cellsat
