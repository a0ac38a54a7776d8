#pragma once
/// @file joint_impedance.h
/// The follower arm's joint impedance controller with gravity and Coriolis compensation
/// (paper Sec. II-E): τ = K (q_d − q) + D (q̇_d − q̇) + g(q) + C(q, q̇) q̇, then the safety stage
/// every command passes: a NaN/Inf guard, the effort limits and the torque-rate limit.

#include "control/model/data.h"
#include "control/model/model.h"

namespace teleloco {

struct JointImpedanceSettings {
  VecN stiffness = (VecN() << 600, 600, 600, 600, 250, 150, 50).finished();  ///< [N·m/rad]
  VecN damping = (VecN() << 50, 50, 50, 50, 30, 25, 15).finished();          ///< [N·m·s/rad]
  double torque_rate_max = 1000.0;  ///< [N·m/s] (the arm's own limit)
};

enum class TorqueFault : unsigned char { kNone, kNonFinite };

class JointImpedanceController {
 public:
  JointImpedanceController(const Model& model, const JointImpedanceSettings& settings)
      : tau_max_(model.tau_max), settings_(settings) {}

  /// data holds g and C q̇ at the measured (q, q̇). Returns the torque to send [N·m].
  const VecN& update(const Data& data, const VecN& q, const VecN& qd, const VecN& q_desired,
                     const VecN& qd_desired, double dt);

  /// The torque the next command starts its rate limit from (e.g. the measured one at start).
  void reset(const VecN& tau) { tau_ = tau; fault_ = TorqueFault::kNone; }
  TorqueFault fault() const { return fault_; }
  const VecN& torque() const { return tau_; }

 private:
  VecN tau_max_;
  JointImpedanceSettings settings_;
  VecN tau_ = VecN::Zero();
  TorqueFault fault_ = TorqueFault::kNone;
};

/// Integrates the HQP's q̇* into the joint reference q_d, kept inside the position limits.
class JointReference {
 public:
  explicit JointReference(const Model& model) : q_min_(model.q_min), q_max_(model.q_max) {}
  /// Re-anchors at the measured q (start-up, mode switch, after a fault): no jump in q_d − q.
  void reset(const VecN& q) { q_d_ = q.cwiseMax(q_min_).cwiseMin(q_max_); }
  const VecN& integrate(const VecN& qd_star, double dt) {
    if (qd_star.allFinite()) q_d_ = (q_d_ + qd_star * dt).cwiseMax(q_min_).cwiseMin(q_max_);
    return q_d_;
  }
  const VecN& position() const { return q_d_; }

 private:
  VecN q_min_, q_max_;
  VecN q_d_ = VecN::Zero();
};

}  // namespace teleloco
