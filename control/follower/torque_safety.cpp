#include "control/follower/torque_safety.h"

#include <cmath>

namespace teleloco {

void TorqueSafety::reset(const VecN& tau) {
  if (tau.allFinite()) {
    tau_ = tau.cwiseMax(-tau_max_).cwiseMin(tau_max_);
    fault_ = TorqueFault::kNone;
  } else {
    tau_.setZero();
    fault_ = TorqueFault::kNonFinite;
  }
}

const VecN& TorqueSafety::apply(const VecN& tau_wanted, double dt) {
  if (!tau_wanted.allFinite() || !(dt > 0.0) || !std::isfinite(dt)) {
    // Hold the last safe command and say so; the supervisor decides what happens next.
    fault_ = TorqueFault::kNonFinite;
    ++non_finite_ticks_;
    return tau_;
  }
  const VecN limited = tau_wanted.cwiseMax(-tau_max_).cwiseMin(tau_max_);
  if (limited != tau_wanted) ++effort_limited_ticks_;
  const double step = rate_max_ * dt;
  const VecN change = limited - tau_;
  if (change.cwiseAbs().maxCoeff() > step) ++rate_limited_ticks_;
  tau_ += change.cwiseMax(-step).cwiseMin(step);
  fault_ = TorqueFault::kNone;
  return tau_;
}

const char* validateTorqueLimits(const VecN& tau_max, double rate_max) {
  if (!((tau_max.array() > 0.0).all() && tau_max.allFinite())) {
    return "tau_max must be positive and finite for every joint [N·m]";
  }
  if (!(rate_max > 0.0 && std::isfinite(rate_max))) {
    return "torque_rate_max must be positive and finite [N·m/s]";
  }
  return "";
}

}  // namespace teleloco
