#include "control/model/kinematics.h"

#include <cmath>

#include "control/model/sin_cos.h"
#include "control/model/unroll.h"

namespace teleloco {
namespace {

bool isUnitZ(const Vec3& axis) { return axis.x() == 0.0 && axis.y() == 0.0 && axis.z() == 1.0; }

/// R · Rot(axis, angle): the joint frame R turned about a unit axis by angle [rad]. Most arms'
/// joints turn about their frame's z axis (every Panda joint does); that case is a plain
/// mixing of two columns, the general one Rodrigues' formula.
Mat3 rotateAboutAxis(const Mat3& R, const Vec3& axis, bool about_z, double angle) {
  const auto [s, c] = sinCos(angle);
  if (about_z) {
    Mat3 out;
    out.col(0) = c * R.col(0) + s * R.col(1);
    out.col(1) = c * R.col(1) - s * R.col(0);
    out.col(2) = R.col(2);
    return out;
  }
  return R * (c * Mat3::Identity() + s * skew(axis) + (1.0 - c) * axis * axis.transpose());
}

/// out = R I Rᵀ for a symmetric I: the lower triangle from R I, mirrored (half the second
/// product, and exactly symmetric).
void rotateSymmetric(const Mat3& R, const Mat3& I, Mat3& out) {
  Mat3 RI;
  RI.noalias() = R * I;
  TELELOCO_UNROLL
  for (int j = 0; j < 3; ++j) {
    TELELOCO_UNROLL
    for (int i = j; i < 3; ++i) {
      const double s = RI(i, 0) * R(j, 0) + RI(i, 1) * R(j, 1) + RI(i, 2) * R(j, 2);
      out(i, j) = s;
      out(j, i) = s;
    }
  }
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
    const bool about_z = isUnitZ(axis);
    const Mat3 local = rotateAboutAxis(placement.R, axis, about_z, q(static_cast<Eigen::Index>(i)));
    Pose& body = data.oMi[i];
    body.R.noalias() = parent.R * local;
    body.p = parent.act(placement.p);
    // The joint's own rotation leaves its axis unchanged, so the axis in the root frame is the
    // body's rotation of it: for a z axis, the body frame's third column.
    if (about_z) {
      data.z[i] = body.R.col(2);
    } else {
      data.z[i].noalias() = body.R * axis;
    }
    data.com[i] = body.act(model.body[i].com);
    rotateSymmetric(body.R, model.body[i].inertia, data.inertia[i]);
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
