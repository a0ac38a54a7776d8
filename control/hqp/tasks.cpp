#include "control/hqp/tasks.h"

#include <algorithm>
#include <cmath>

#include "control/model/indices.h"

namespace teleloco {

Vec3 orientationError(const Mat3& R_desired, const Mat3& R_actual) {
  // Through the quaternion of R_desired R_actualᵀ, its sign chosen for the short way round.
  Eigen::Quaterniond dq(R_desired * R_actual.transpose());
  dq.normalize();
  if (dq.w() < 0.0) dq.coeffs() = -dq.coeffs();
  const Vec3 v = dq.vec();
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v;  // small angle: log ≈ 2 v
  const double angle = 2.0 * std::atan2(s, dq.w());
  return (angle / s) * v;
}

void clikPoseTask(const Data& data, const Pose& desired, const Vec6& twist_desired,
                  const Vec6& gains, Jacobian& A, Vec6& b) {
  A = data.J;
  Vec6 error;
  error << desired.p - data.oMtip.p, orientationError(desired.R, data.oMtip.R);
  b = twist_desired + gains.cwiseProduct(error);
}

void clikPositionTask(const Data& data, const Vec3& desired, const Vec3& velocity_desired,
                      const Vec3& gains, Eigen::Matrix<double, 3, kDof>& A, Vec3& b) {
  A = data.J.topRows<3>();
  b = velocity_desired + gains.cwiseProduct(desired - data.oMtip.p);
}

void clikOrientationTask(const Data& data, const Mat3& desired, const Vec3& omega_desired,
                         const Vec3& gains, Eigen::Matrix<double, 3, kDof>& A, Vec3& b) {
  A = data.J.bottomRows<3>();
  b = omega_desired + gains.cwiseProduct(orientationError(desired, data.oMtip.R));
}

void jointRangeTask(const Model& model, const VecN& q, const VecN& q_bar, double gain, MatN& A,
                    VecN& b) {
  A = (0.5 * (model.q_max - model.q_min)).cwiseInverse().asDiagonal();
  b = -gain * jointRangeDeviation(model, q, q_bar);
}

void manipulabilityTask(double m, const VecN& gradient, double dt, double ascent_gain,
                        Eigen::Matrix<double, 1, kDof>& A, double& b) {
  A = dt * gradient.transpose();
  // k = ∞ is eq. 15 as printed (and ∞ · 0 at a zero gradient is no number).
  b = std::isinf(ascent_gain) ? m : std::min(m, ascent_gain * dt * gradient.squaredNorm());
}

void regularisationTask(const Model& model, MatN& A, VecN& b) {
  A = model.qd_max.cwiseSqrt().cwiseInverse().asDiagonal();
  b.setZero();
}

}  // namespace teleloco
