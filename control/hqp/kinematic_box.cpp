#include "control/hqp/kinematic_box.h"

#include <algorithm>
#include <cmath>

namespace teleloco {
namespace {
// The viability argument is exact; in floating point touching intervals may miss by this much.
constexpr double kRounding = 1e-12;  // [rad/s]
}  // namespace

KinematicLimits kinematicLimits(const Model& model, const VecN& qdd_max) {
  return {model.q_min, model.q_max, model.qd_max, qdd_max};
}

double brakingVelocity(double distance, double deceleration, double dt) {
  // Root of v dt + v² / (2a) = d.
  const double d = std::max(distance, 0.0);
  return deceleration * (std::sqrt(dt * dt + 2.0 * d / deceleration) - dt);
}

void kinematicVelocityBox(const KinematicLimits& limits, const VecN& q, const VecN& qd_previous,
                          double dt, VelocityBox& box) {
  for (int i = 0; i < kDof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double to_upper = limits.q_max(i) - q(i);
    const double to_lower = q(i) - limits.q_min(i);
    const double a = limits.qdd_max(i);
    const double v_max = limits.qd_max(i);

    // The safe interval always contains 0 (or, outside the range, the way back).
    double safe_lower = 0.0;
    double safe_upper = 0.0;
    if (to_upper < 0.0 || to_lower < 0.0) {
      // Outside the range (tracking error, or a bad start): never further out; the way back is
      // left to the acceleration bound and the tasks, so there is no jump.
      safe_lower = to_lower < 0.0 ? 0.0 : -v_max;
      safe_upper = to_upper < 0.0 ? 0.0 : v_max;
      box.source[k] = BoxSource::kOutsideLimits;
    } else {
      // Position (eq. 17, first row), braking distance and velocity (second row).
      safe_upper = std::min({to_upper / dt, brakingVelocity(to_upper, a, dt), v_max});
      safe_lower = std::max({-to_lower / dt, -brakingVelocity(to_lower, a, dt), -v_max});
      box.source[k] = BoxSource::kAll;
    }
    // Acceleration (third row).
    const double accel_lower = qd_previous(i) - a * dt;
    const double accel_upper = qd_previous(i) + a * dt;
    box.lower(i) = std::max(safe_lower, accel_lower);
    box.upper(i) = std::min(safe_upper, accel_upper);
    if (box.lower(i) > box.upper(i) + kRounding) {
      // Already faster than the braking distance allows: safety wins, at the safe velocity
      // nearest to what the acceleration bound allows.
      const double v = accel_lower > safe_upper ? safe_upper : safe_lower;
      box.lower(i) = v;
      box.upper(i) = v;
      if (box.source[k] == BoxSource::kAll) box.source[k] = BoxSource::kNoAcceleration;
    } else if (box.lower(i) > box.upper(i)) {
      box.lower(i) = box.upper(i);  // touching intervals, apart only by rounding
    }
  }
}

}  // namespace teleloco
