#pragma once
/// @file arm.h
/// A 7-DoF torque-controlled arm (FCI-like): the joint state in, joint torques out. The leader
/// and the follower arm use the same interface.

#include <array>
#include <cstdint>

#include "hal/device.h"
#include "hal/time.h"

namespace teleloco::hal {

inline constexpr int kArmJoints = 7;
using JointArray = std::array<double, kArmJoints>;

struct ArmState {
  JointArray q{};             ///< joint positions [rad]
  JointArray dq{};            ///< joint velocities [rad/s]
  JointArray tau_measured{};  ///< measured joint torques [N·m]
  Nanoseconds stamp = 0;      ///< when the state was sampled
  std::uint64_t sequence = 0; ///< the arm's cycle (its millisecond, as the vendor's ids): a gap is missed cycles
  std::uint32_t faults = kFaultNone;
  /// Link quality: the fraction of the last 100 commands the arm received in time (1 where
  /// there is no link), and the states this side never saw.
  float command_success_rate = 1.0f;
  std::uint64_t states_lost = 0;
};

struct ArmCommand {
  JointArray tau{};           ///< desired joint torques, gravity included [N·m]
  std::uint64_t sequence = 0; ///< the state sequence this command answers
  /// The last command of the stream: the arm applies it, then leaves torque control and holds
  /// itself (on its own live state, as in idle) until the next activate(). What a controller sends when it can no longer trust the state it would close
  /// the loop on.
  bool release = false;
};

class Arm : public Device {
 public:
  /// The latest state; kError if not active (state.faults then says why).
  virtual Status read(ArmState& state) = 0;
  virtual Status write(const ArmCommand& command) = 0;
};

}  // namespace teleloco::hal
