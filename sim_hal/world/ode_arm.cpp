#include "sim_hal/world/ode_arm.h"

#include <algorithm>
#include <cmath>

#include "control/model/kinematics.h"

namespace teleloco::sim {

void toOde(const Mat3& R, dMatrix3 out) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out[4 * r + c] = R(r, c);
    out[4 * r + 3] = 0.0;
  }
}

Mat3 fromOde(const dReal* R) {
  Mat3 out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out(r, c) = R[4 * r + c];
  }
  return out;
}

namespace {

/// Link frames in W at q, from the model's own forward kinematics. Start-up only: the physics
/// that moves the bodies afterwards is ODE's, so the tests comparing the two stay meaningful.
std::array<Pose, kDof> linkFrames(const Model& model, const Pose& root, const VecN& q) {
  Data data;
  forwardKinematics(model, data, q);
  std::array<Pose, kDof> frames;
  for (std::size_t i = 0; i < kDof; ++i) frames[i] = root * data.oMi[i];
  return frames;
}

}  // namespace

void OdeArm::place(const Pose& root, const VecN& q, bool zero_velocity) {
  const std::array<Pose, kDof> frames = linkFrames(*model_, root, q);
  for (std::size_t i = 0; i < kDof; ++i) {
    const Pose& frame = frames[i];
    const Vec3 com = frame.act(model_->body[i].com);
    dBodySetPosition(bodies_[i], com.x(), com.y(), com.z());
    dMatrix3 R;
    toOde(frame.R, R);
    dBodySetRotation(bodies_[i], R);
    if (zero_velocity) {
      dBodySetLinearVel(bodies_[i], 0.0, 0.0, 0.0);
      dBodySetAngularVel(bodies_[i], 0.0, 0.0, 0.0);
    }
  }
}

void OdeArm::build(dWorldID world, const Model& model, dBodyID root_body, const Pose& root,
                   const VecN& q0) {
  model_ = &model;
  q_mid_ = 0.5 * (model.q_min + model.q_max);
  for (std::size_t i = 0; i < kDof; ++i) {
    bodies_[i] = dBodyCreate(world);
    const BodyInertia& b = model.body[i];
    dMass m;
    // About the CoM (ODE's body reference point), in the body axes = the link axes.
    dMassSetParameters(&m, b.mass, 0.0, 0.0, 0.0, b.inertia(0, 0), b.inertia(1, 1),
                       b.inertia(2, 2), b.inertia(0, 1), b.inertia(0, 2), b.inertia(1, 2));
    dBodySetMass(bodies_[i], &m);
  }
  place(root, q_mid_, true);

  const std::array<Pose, kDof> frames = linkFrames(model, root, q_mid_);
  for (std::size_t i = 0; i < kDof; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    // Body i is node 0 so the hinge angle, its rate and dJointAddHingeTorque all have the
    // sign of q_i (child relative to parent about the axis).
    dBodyID parent = i == 0 ? root_body : bodies_[i - 1];
    joints_[i] = dJointCreateHinge(world, nullptr);
    dJointAttach(joints_[i], bodies_[i], parent);
    const Vec3 anchor = frames[i].p;
    const Vec3 axis = frames[i].R * model.axis[i].normalized();  // R_joint·a = R_body·a
    dJointSetHingeAnchor(joints_[i], anchor.x(), anchor.y(), anchor.z());
    // Setting the axis records the zero of the hinge angle: here, at q_mid.
    dJointSetHingeAxis(joints_[i], axis.x(), axis.y(), axis.z());
    dJointSetHingeParam(joints_[i], dParamLoStop, model.q_min(k) - q_mid_(k));
    dJointSetHingeParam(joints_[i], dParamHiStop, model.q_max(k) - q_mid_(k));
    // Stops as hard as the rest of the joint: the LCP makes them exact; the ERP removes a
    // penetration within a few steps, the small CFM keeps the LCP well conditioned.
    dJointSetHingeParam(joints_[i], dParamStopERP, 0.2);
    dJointSetHingeParam(joints_[i], dParamStopCFM, 1e-9);
    dJointSetHingeParam(joints_[i], dParamBounce, 0.0);
  }
  place(root, q0, true);
  tau_.setZero();
  readState();
}

void OdeArm::applyTorque(const VecN& tau) {
  for (std::size_t i = 0; i < kDof; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    const double t = std::isfinite(tau(k)) ? tau(k) : 0.0;
    tau_(k) = std::clamp(t, -model_->tau_max(k), model_->tau_max(k));
    dJointAddHingeTorque(joints_[i], tau_(k) - model_->damping(k) * qd_(k));
  }
}

void OdeArm::readState() {
  for (std::size_t i = 0; i < kDof; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    q_(k) = q_mid_(k) + dJointGetHingeAngle(joints_[i]);
    qd_(k) = dJointGetHingeAngleRate(joints_[i]);
  }
}

Pose OdeArm::linkPose(int i) const {
  const dBodyID b = bodies_[static_cast<std::size_t>(i)];
  const Mat3 R = fromOde(dBodyGetRotation(b));
  const dReal* c = dBodyGetPosition(b);
  const Vec3 com(c[0], c[1], c[2]);
  return Pose{R, com - R * model_->body[static_cast<std::size_t>(i)].com};
}

Pose OdeArm::tipPose() const { return linkPose(kDof - 1) * model_->last_to_tip; }

Vec6 OdeArm::tipTwist() const {
  const Vec3 p = tipPose().p;
  dVector3 v;
  dBodyGetPointVel(lastBody(), p.x(), p.y(), p.z(), v);
  const dReal* w = dBodyGetAngularVel(lastBody());
  Vec6 twist;
  twist << v[0], v[1], v[2], w[0], w[1], w[2];
  return twist;
}

}  // namespace teleloco::sim
