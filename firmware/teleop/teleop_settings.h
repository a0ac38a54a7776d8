#pragma once
/// @file teleop_settings.h
/// Everything the two sides of the teleoperation system are configured with at start-up, as
/// plain structs (the loop never looks a parameter up by name): the operator's station, the robot,
/// and the pair a one-process simulation composes.

#include "control/base/mecanum.h"
#include "control/follower/joint_impedance.h"
#include "control/hqp/stack.h"
#include "control/interfaces/leader_arm.h"
#include "control/interfaces/modes.h"
#include "control/interfaces/motion_axis_processor.h"
#include "control/interfaces/mouse_mapping.h"
#include "control/interfaces/operator_reference.h"
#include "firmware/teleop/link_supervisor.h"
#include "hal/time.h"

namespace teleloco::exec {

enum class OperatorInterface : unsigned char { kMouse, kArm };

struct StationSettings {
  OperatorInterface interface = OperatorInterface::kArm;
  /// The control mode at start-up (a station without mode keys stays in it).
  ControlMode initial_mode = ControlMode::kLocomotion;
  // User interface I, the 3D mouse.
  MotionAxisSettings mouse_axes{};
  MouseMappingSettings mouse_mapping{};
  // User interface II, the leader arm.
  LeaderImpedanceSettings leader_impedance{};
  double leader_torque_rate_max = 1000.0;  ///< the leader's safety stage [N·m/s]
  HandleVelocityPlanner handle_planner{};
  PivotReference pivot{};                  ///< the ergonomic pivot, leader root frame
  Mat3 alignment = Mat3::Identity();       ///< leader root axes → follower arm root axes
  double scale = 1.0;                      ///< follower motion per handle motion
  // Supervision.
  LinkTimeouts link{};
  hal::Nanoseconds stale_timeout = 50 * hal::kMillisecond;  ///< older operator input is a fault
  /// Consecutive late ticks (more than 1.5 periods apart) tolerated; one more is a fault.
  int overrun_limit = 5;
};

/// Each tick's time step is the clock's time since the tick before, bounded to [kMinStep,
/// kMaxStep] [s]: a late tick must not make the integrators jump, and a step never collapses to 0
/// (the velocity bounds divide by it). The pace comes from the clock and the arm's new states,
/// never from wake-ups (firmware/programs/arm_paced_loop.h).
inline constexpr double kMinStep = 0.1e-3;
inline constexpr double kMaxStep = 5e-3;
/// The shortest stale timeout of a device's state: two ticks.
inline constexpr hal::Nanoseconds kMinStaleTimeout = 2 * hal::kMillisecond;

struct RobotSettings {
  StackSettings stack = StackSettings::paperDefaults();
  bool manipulability = true;              ///< eq. 15 on (the paper's comparison switches it)
  JointImpedanceSettings impedance{};
  ReferenceBounds reference_bounds{};      ///< wind-up: the tip reference stays this close
  // The base.
  MecanumGeometry geometry{};
  BaseLimits base_limits{};
  Vec3 base_start = Vec3::Zero();          ///< odometry's initial x, y [m], yaw [rad]
  // Supervision.
  LinkTimeouts link{};
  hal::Nanoseconds stale_timeout = 50 * hal::kMillisecond;  ///< older device state is a fault
  /// Consecutive late ticks (more than 1.5 periods apart) tolerated; one more is a fault.
  int overrun_limit = 5;
};

/// Both sides, as one process composes them (teleloco sim).
struct TeleopSettings {
  StationSettings station{};
  RobotSettings robot{};
};

}  // namespace teleloco::exec
