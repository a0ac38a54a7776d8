#include "control/follower/joint_impedance.h"

#include <cmath>

namespace teleloco {

const char* validate(const JointImpedanceSettings& s) {
  if (!((s.stiffness.array() > 0.0).all() && s.stiffness.allFinite())) {
    return "stiffness must be positive and finite for every joint [N·m/rad]";
  }
  if (!((s.damping.array() >= 0.0).all() && s.damping.allFinite())) {
    return "damping must be non-negative and finite for every joint [N·m·s/rad]";
  }
  if (!(s.torque_rate_max > 0.0 && std::isfinite(s.torque_rate_max))) {
    return "torque_rate_max must be positive and finite [N·m/s]";
  }
  if (!((s.max_joint_lag.array() > 0.0).all() && s.max_joint_lag.allFinite())) {
    return "max_joint_lag must be positive and finite for every joint [rad]";
  }
  return "";
}

const VecN& JointImpedanceController::update(const Data& data, const VecN& q, const VecN& qd,
                                             const VecN& q_desired, const VecN& qd_desired,
                                             double dt) {
  const VecN command = settings_.stiffness.cwiseProduct(q_desired - q) +
                       settings_.damping.cwiseProduct(qd_desired - qd) + data.g + data.c;
  return safety_.apply(command, dt);
}

void JointReference::reset(const VecN& q) {
  q_d_ = q.cwiseMax(q_min_).cwiseMin(q_max_);
  qd_d_.setZero();
  lagging_ = 0;
}

const VecN& JointReference::integrate(const VecN& qd_star, const VecN& q, double dt) {
  lagging_ = 0;
  if (!qd_star.allFinite() || !q.allFinite() || !(dt > 0.0) || !std::isfinite(dt)) {
    qd_d_.setZero();
    return q_d_;
  }
  for (int i = 0; i < kDof; ++i) {
    const double integrated = q_d_(i) + qd_star(i) * dt;
    double bounded = integrated;
    if (bounded > q(i) + max_lag_(i)) {
      bounded = q(i) + max_lag_(i);
      ++lagging_;
    } else if (bounded < q(i) - max_lag_(i)) {
      bounded = q(i) - max_lag_(i);
      ++lagging_;
    }
    bounded = std::fmin(std::fmax(bounded, q_min_(i)), q_max_(i));
    qd_d_(i) = bounded == integrated ? qd_star(i) : (bounded - q_d_(i)) / dt;
    q_d_(i) = bounded;
  }
  return q_d_;
}

}  // namespace teleloco
