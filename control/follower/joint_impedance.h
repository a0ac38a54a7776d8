#pragma once
/// @file joint_impedance.h
/// The follower arm's joint impedance controller with gravity and Coriolis compensation
/// (paper Sec. II-E): τ = K (q_d − q) + D (q̇_d − q̇) + g(q) + C(q, q̇) q̇, then the safety stage
/// every command passes (TorqueSafety: a NaN/Inf guard, the effort limits and the torque-rate
/// limit). And the joint reference q_d it tracks, integrated from the HQP's q̇*.

#include "control/follower/torque_safety.h"
#include "control/model/data.h"
#include "control/model/model.h"

namespace teleloco {

struct JointImpedanceSettings {
  VecN stiffness = (VecN() << 600, 600, 600, 600, 250, 150, 50).finished();  ///< K [N·m/rad]
  VecN damping = (VecN() << 50, 50, 50, 50, 30, 25, 15).finished();          ///< D [N·m·s/rad]
  double torque_rate_max = 1000.0;  ///< [N·m/s] (the arm's own limit)
  /// Bound on |q_d − q| per joint [rad]: the reference never runs further ahead of the arm, so
  /// a blocked arm does not wind q_d up and, let go, does not snap back at τ_max. Per joint,
  /// because K and τ_max are: K·lag = 36, 36, 36, 36, 5, 4.5, 5 N·m, about 40 % of the Panda's
  /// 87 / 12 N·m, and 3.5 to 20 times the largest lag of the paper's simulated experiments
  /// (0.017, 0.017, 0.013, 0.011, 0.0025, 0.004, 0.004 rad), so a tracking arm never meets it.
  VecN max_joint_lag = (VecN() << 0.06, 0.06, 0.06, 0.06, 0.02, 0.03, 0.1).finished();
};

/// Empty if the settings are usable, else what is wrong (names the key and its unit).
const char* validate(const JointImpedanceSettings& settings);

class JointImpedanceController {
 public:
  JointImpedanceController(const Model& model, const JointImpedanceSettings& settings)
      : settings_(settings), safety_(model.tau_max, settings.torque_rate_max) {}

  /// data holds g and C q̇ at the measured (q, q̇). Returns the torque to send [N·m].
  const VecN& update(const Data& data, const VecN& q, const VecN& qd, const VecN& q_desired,
                     const VecN& qd_desired, double dt);

  /// The torque the next command starts its rate limit from (e.g. the measured one at start).
  void reset(const VecN& tau) { safety_.reset(tau); }
  TorqueFault fault() const { return safety_.fault(); }
  const VecN& torque() const { return safety_.torque(); }
  /// The safety stage, for its counters.
  const TorqueSafety& safety() const { return safety_; }

 private:
  JointImpedanceSettings settings_;
  TorqueSafety safety_;
};

/// Integrates the HQP's q̇* into the joint reference q_d, kept inside the position limits and
/// within a bounded lag of the measured q.
class JointReference {
 public:
  /// max_lag: the bound on |q_d − q| per joint [rad], > 0.
  JointReference(const Model& model, const VecN& max_lag)
      : q_min_(model.q_min), q_max_(model.q_max), max_lag_(max_lag) {}

  /// Re-anchors at the measured q (start-up, mode switch, after a fault): no jump in q_d − q.
  void reset(const VecN& q);

  /// One tick: q_d += q̇* dt [s], then q_d is bounded to q ± max_lag (q the measured joint
  /// position [rad]) and to the position limits, which win where the two conflict. A non-finite
  /// q̇*, q or dt, or dt ≤ 0, leaves q_d where it is. Allocation-free.
  const VecN& integrate(const VecN& qd_star, const VecN& q, double dt);

  const VecN& position() const { return q_d_; }  ///< q_d [rad]
  /// q̇_d [rad/s] for the impedance's damping term: q̇* where no bound acted this tick, else the
  /// rate q_d actually moved at (so a held reference does not pull with D q̇*).
  const VecN& velocity() const { return qd_d_; }
  /// Joints whose q_d the lag bound held back this tick (0 while the arm tracks its reference).
  int laggingJoints() const { return lagging_; }

 private:
  VecN q_min_, q_max_, max_lag_;
  VecN q_d_ = VecN::Zero();
  VecN qd_d_ = VecN::Zero();
  int lagging_ = 0;
};

}  // namespace teleloco
