#include "control/follower/follower_arm.h"

namespace teleloco {

void FollowerArm::reset(const VecN& q, const VecN& tau) {
  reference_.reset(q);
  impedance_.reset(tau);
  qd_star_.setZero();
  stack_.resetWarmStart();
  result_ = &held_;
  fault_ = FollowerFault::kNone;
}

const VecN& FollowerArm::update(const Data& data, const TipReference& reference, bool hold,
                                double dt) {
  fault_ = FollowerFault::kNone;
  if (hold) {
    qd_star_.setZero();
    result_ = &held_;
  } else {
    result_ = &stack_.update(data, reference, reference_.velocity(), dt);
    const hqp::Status status = result_->status;
    if (status == hqp::Status::kOk || status == hqp::Status::kIterationLimit) {
      qd_star_ = result_->x;  // feasible in both cases (the cap returns the best feasible point)
    } else {
      qd_star_.setZero();
      fault_ = FollowerFault::kSolver;
    }
  }
  const VecN& q_d = reference_.integrate(qd_star_, data.q, dt);
  if (reference_.laggingJoints() > 0) ++reference_bounded_ticks_;
  impedance_.update(data, data.q, data.qd, q_d, reference_.velocity(), dt);
  if (impedance_.fault() != TorqueFault::kNone) fault_ = FollowerFault::kTorque;
  return impedance_.torque();
}

}  // namespace teleloco
