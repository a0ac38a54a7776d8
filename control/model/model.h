#pragma once
/// @file model.h
/// The immutable, fixed-size kinematic and dynamic description of a serial arm of kDof revolute
/// joints (Pinocchio's Model/Data split with compile-time sizes). A Model is built once at
/// start-up, by buildModel() from a ChainDescription (see model_builder.h) or by loadUrdfModel()
/// (urdf_loader.h); the per-tick algorithms only read it.

#include <array>
#include <string>

#include "control/model/types.h"

namespace teleloco {

/// Mass properties of one rigid body, expressed in that body's frame.
struct BodyInertia {
  double mass = 0.0;                 ///< [kg]
  Vec3 com = Vec3::Zero();           ///< centre of mass in the body frame [m]
  Mat3 inertia = Mat3::Zero();       ///< rotational inertia about the CoM, body axes [kg·m²]
};

struct Model {
  /// Placement of joint i's frame in the frame of body i−1 (body −1 is the root link) when
  /// q_i = 0. Fixed joints on the chain are folded into these placements.
  std::array<Pose, kDof> parent_to_joint;
  /// Unit rotation axis of joint i, in joint i's frame.
  std::array<Vec3, kDof> axis;
  /// Body i is the link moved by joint i, with every link fixed to it on the chain lumped in.
  std::array<BodyInertia, kDof> body;
  /// Placement of the tip frame in the frame of the last body.
  Pose last_to_tip;

  VecN q_min;    ///< lower position limits [rad]
  VecN q_max;    ///< upper position limits [rad]
  VecN qd_max;   ///< velocity limits (symmetric) [rad/s]
  VecN tau_max;  ///< effort limits (symmetric) [N·m]
  VecN damping;  ///< viscous joint damping from the description [N·m·s/rad]

  /// Gravitational acceleration in the root frame [m/s²].
  Vec3 gravity = Vec3(0.0, 0.0, -9.81);

  std::string source;                         ///< where the model came from (file name)
  std::string root_link;                      ///< name of the root frame
  std::string tip_link;                       ///< name of the tip frame
  std::array<std::string, kDof> joint_names;  ///< moving joints, root to tip
  std::array<std::string, kDof> link_names;   ///< body i's link name
};

}  // namespace teleloco
