#include "control/model/kinematics.h"

#include <cmath>

#include "control/model/unroll.h"

namespace teleloco {
namespace {

/// R · Rot(axis, angle): the joint frame R turned about a unit axis by angle [rad]. Most arms'
/// joints turn about their frame's z axis (every Panda joint does); that case is a plain
/// mixing of two columns, the general one Rodrigues' formula.
Mat3 rotateAboutAxis(const Mat3& R, const Vec3& axis, double angle) {
  const double s = std::sin(angle);
  const double c = std::cos(angle);
  if (axis.x() == 0.0 && axis.y() == 0.0 && axis.z() == 1.0) {
    Mat3 out;
    out.col(0) = c * R.col(0) + s * R.col(1);
    out.col(1) = c * R.col(1) - s * R.col(0);
    out.col(2) = R.col(2);
    return out;
  }
  return R * (c * Mat3::Identity() + s * skew(axis) + (1.0 - c) * axis * axis.transpose());
}

}  // namespace

void forwardKinematics(const Model& model, Data& data, const VecN& q) {
  data.q = q;
  // Body i's frame in its parent's is the fixed joint placement F turned about the joint axis:
  // F·Rot(axis, q_i). That local product does not depend on the chain, so each body costs the
  // chain one rotation product, not two.
  Pose parent;  // the root frame
  TELELOCO_UNROLL
  for (std::size_t i = 0; i < kDof; ++i) {
    const Pose& placement = model.parent_to_joint[i];
    const Vec3& axis = model.axis[i];
    const Mat3 local = rotateAboutAxis(placement.R, axis, q(static_cast<Eigen::Index>(i)));
    const Vec3 axis_in_parent = placement.R * axis;
    Pose& body = data.oMi[i];
    body.R.noalias() = parent.R * local;
    body.p = parent.act(placement.p);
    data.z[i].noalias() = parent.R * axis_in_parent;
    data.com[i] = body.act(model.body[i].com);
    data.inertia[i] = body.R * model.body[i].inertia * body.R.transpose();
    parent = body;
  }
  data.oMtip = parent * model.last_to_tip;
}

void computeJacobian(Data& data) {
  const Vec3& tip = data.oMtip.p;
  TELELOCO_UNROLL
  for (int i = 0; i < kDof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    data.J.col(i).head<3>() = data.z[k].cross(tip - data.oMi[k].p);
    data.J.col(i).tail<3>() = data.z[k];
  }
}

void computeVelocities(Data& data, const VecN& qd) {
  data.qd = qd;
  Vec3 w = Vec3::Zero();       // angular velocity of the previous body
  Vec3 v = Vec3::Zero();       // velocity of the previous joint origin (root origin at rest)
  Vec3 p_prev = Vec3::Zero();
  TELELOCO_UNROLL
  for (std::size_t i = 0; i < kDof; ++i) {
    const Vec3& p = data.oMi[i].p;
    v += w.cross(p - p_prev);  // joint i's origin is a point of body i−1
    w += data.z[i] * qd(static_cast<Eigen::Index>(i));
    data.omega[i] = w;
    data.v_joint[i] = v;
    p_prev = p;
  }
  const Vec3 v_tip = v + w.cross(data.oMtip.p - p_prev);
  data.tip_twist << v_tip, w;


  TELELOCO_UNROLL
  for (int i = 0; i < kDof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    // The axis of joint i turns with body i (its own rotation leaves it unchanged).
    const Vec3 z_dot = data.omega[k].cross(data.z[k]);
    data.Jdot.col(i).head<3>() = z_dot.cross(data.oMtip.p - data.oMi[k].p) +
                                 data.z[k].cross(v_tip - data.v_joint[k]);
    data.Jdot.col(i).tail<3>() = z_dot;
  }
  data.Jdot_qd.noalias() = data.Jdot * qd;
}

Jacobian jacobianPartialDerivative(const Data& data, int k) {
  Jacobian dJ;
  const Vec3& z_k = data.z[static_cast<std::size_t>(k)];
  TELELOCO_UNROLL
  for (int i = 0; i < kDof; ++i) {
    if (i >= k) {
      // Joint k rotates column i's axis and lever arm rigidly.
      dJ.col(i).head<3>() = z_k.cross(data.J.col(i).head<3>());
      dJ.col(i).tail<3>() = z_k.cross(data.J.col(i).tail<3>());
    } else {
      // Joint k moves only the tip: ∂p_tip/∂q_k is column k's linear part.
      dJ.col(i).head<3>() = data.z[static_cast<std::size_t>(i)].cross(data.J.col(k).head<3>());
      dJ.col(i).tail<3>().setZero();
    }
  }
  return dJ;
}

}  // namespace teleloco
