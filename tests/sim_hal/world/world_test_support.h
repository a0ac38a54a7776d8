#pragma once
/// @file world_test_support.h
/// Settings and model helpers shared by the world's tests.

#include <memory>

#include "control/model/data.h"
#include "control/model/dynamics.h"
#include "control/model/kinematics.h"
#include "sim_hal/world/world.h"
#include "tests/support/panda.h"

namespace teleloco::sim::test {

/// The Panda's "ready" pose, well inside every limit.
inline VecN readyQ() {
  VecN q;
  q << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  return q;
}

inline WorldSettings defaultSettings() {
  WorldSettings s;
  s.arm_mount.p = Vec3(0.2, 0.0, 0.4);
  s.follower_q0 = readyQ();
  s.leader_root.p = Vec3(3.0, 1.0, 0.8);
  s.leader_root.R = Eigen::AngleAxisd(2.0, Vec3::UnitZ()).toRotationMatrix();  // facing the base
  s.leader_q0 = readyQ();
  return s;
}

/// Our model's gravity torque g(q) for an arm whose root frame has orientation R_root in W.
inline VecN gravityTorque(const Model& model, Data& data, const VecN& q, const Mat3& R_root,
                          double g = 9.81) {
  Model m = model;  // only the gravity vector differs
  m.gravity = R_root.transpose() * Vec3(0.0, 0.0, -g);
  forwardKinematics(m, data, q);
  computeGravity(m, data);
  return data.g;
}

}  // namespace teleloco::sim::test
