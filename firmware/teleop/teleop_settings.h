#pragma once
/// @file teleop_settings.h
/// Everything the teleoperation system is configured with at start-up, as plain structs (the
/// loop never looks a parameter up by name).

#include "control/base/mecanum.h"
#include "control/follower/joint_impedance.h"
#include "control/hqp/stack.h"
#include "control/interfaces/leader_arm.h"
#include "control/interfaces/motion_axis_processor.h"
#include "control/interfaces/mouse_mapping.h"
#include "hal/time.h"

namespace teleloco::exec {

enum class OperatorInterface : unsigned char { kMouse, kArm };

struct TeleopSettings {
  OperatorInterface interface = OperatorInterface::kArm;
  StackSettings stack = StackSettings::paperDefaults();
  bool manipulability = true;              ///< eq. 15 on (the paper's comparison switches it)
  JointImpedanceSettings impedance{};
  // User interface I, the 3D mouse.
  MotionAxisSettings mouse_axes{};
  MouseMappingSettings mouse_mapping{};
  // User interface II, the leader arm.
  LeaderImpedanceSettings leader_impedance{};
  HandleVelocityPlanner handle_planner{};
  PivotReference pivot{};                  ///< the ergonomic pivot, leader root frame
  Mat3 alignment = Mat3::Identity();       ///< leader root axes → follower arm root axes
  double scale = 1.0;                      ///< follower motion per handle motion
  // The base.
  MecanumGeometry geometry{};
  BaseLimits base_limits{};
  Vec3 base_start = Vec3::Zero();          ///< odometry's initial x, y [m], yaw [rad]
  // Supervision.
  hal::Nanoseconds stale_timeout = 50 * hal::kMillisecond;  ///< older input is a fault
};

}  // namespace teleloco::exec
