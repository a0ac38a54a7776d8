#pragma once
/// @file telemetry_record.h
/// One decimated sample of the loop, as it leaves through the SPSC ring: a POD of fixed arrays
/// (no strings, no pointers), copied by value. The CSV writer turns it into one line.

#include <array>
#include <cstdint>

#include "control/hqp/problem.h"
#include "hal/time.h"

namespace teleloco::exec {

struct TelemetryRecord {
  hal::Nanoseconds time = 0;           ///< the tick's clock time
  std::uint8_t control_mode = 0;       ///< 0 locomotion, 1 manipulation
  std::uint8_t motion_mode = 0;        ///< 0 translation, 1 rotation
  std::uint8_t hqp_status = 0;         ///< hqp::Status
  std::uint8_t holding = 0;            ///< 1: the robot holds (arm pose frozen, base ramping to zero)
  std::uint8_t link_state = 0;         ///< the robot's view of the link (hal::LinkState)
  std::uint32_t faults = 0;            ///< the supervisor's fault bits present this tick
  std::uint32_t epoch = 0;             ///< the operator's anchoring in effect
  std::uint8_t reference_bounded = 0;  ///< 1: the tip reference was held within its wind-up bound
  std::uint8_t joints_bounded = 0;     ///< joints whose q_d was held within its lag bound
  std::int32_t hqp_iterations = 0;
  std::array<double, 3> base_twist{};  ///< commanded base twist after the limiter [m/s, rad/s]
  std::array<double, 4> wheels{};      ///< commanded wheel speeds [rad/s]
  std::array<double, 7> q{};           ///< follower joint positions [rad]
  std::array<double, 7> qd_star{};     ///< HQP joint velocity command [rad/s]
  std::array<double, 7> tau{};         ///< follower torque command [N·m]
  std::array<double, 3> tip{};         ///< follower tip position, arm root frame [m]
  std::array<double, 4> tip_quaternion{};  ///< (w, x, y, z), arm root frame
  std::array<double, 3> reference{};   ///< tip reference position, arm root frame [m]
  std::array<double, 3> base_pose{};   ///< odometry x, y [m], yaw [rad], world frame
  double manipulability = 0.0;         ///< m(q)
  double error_position = 0.0;         ///< |p_ref − p_tip| [m]
  double error_rotation = 0.0;         ///< rotation angle from tip to reference [rad]
  std::array<double, hqp::kMaxLevels> objectives{};  ///< HQP objective per level (every level a stack may have)
  double arm_success_rate = 1.0;       ///< follower arm link: commands received of the last 100 [1]
  std::uint64_t arm_states_lost = 0;   ///< follower arm link: states never received
  std::uint16_t base_drive_error = 0;  ///< the error code a wheel drive reported (EMCY), 0: none
  double link_round_trip = 0.0;        ///< station↔robot link, smoothed round trip [s]
  double link_success_rate = 0.0;      ///< fresh commands of the last 100 ticks [1]
  double link_age = 0.0;               ///< since the newest fresh command [s]
  double follower_state_age = 0.0;     ///< since the follower's newest state arrived [s]
  /// Simulation only: the world's ground truth (NaN on hardware).
  std::array<double, 3> truth_tip{};   ///< follower tip position, world frame [m]
  std::array<double, 3> truth_base{};  ///< base x, y [m], yaw [rad], world frame
};

}  // namespace teleloco::exec
