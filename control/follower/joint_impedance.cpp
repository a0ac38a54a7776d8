#include "control/follower/joint_impedance.h"

namespace teleloco {

const VecN& JointImpedanceController::update(const Data& data, const VecN& q, const VecN& qd,
                                             const VecN& q_desired, const VecN& qd_desired,
                                             double dt) {
  const VecN command = settings_.stiffness.cwiseProduct(q_desired - q) +
                       settings_.damping.cwiseProduct(qd_desired - qd) + data.g + data.c;
  if (!command.allFinite() || !(dt > 0.0)) {
    // Hold the last safe command and say so; the supervisor decides what happens next.
    fault_ = TorqueFault::kNonFinite;
    return tau_;
  }
  const VecN limited = command.cwiseMax(-tau_max_).cwiseMin(tau_max_);
  const double step = settings_.torque_rate_max * dt;
  tau_ += (limited - tau_).cwiseMax(-step).cwiseMin(step);
  fault_ = TorqueFault::kNone;
  return tau_;
}

}  // namespace teleloco
