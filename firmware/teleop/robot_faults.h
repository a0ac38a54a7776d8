#pragma once
/// @file robot_faults.h
/// The robot supervisor's fault bits: what the robot reports in every status (docs/protocols.md
/// §4.3, "supervisor fault bits"), so the station reads them as the robot means them.

#include <cstdint>

namespace teleloco::exec {

/// The robot supervisor's fault bits, present this tick (they clear when the cause does).
enum SupervisorFault : std::uint32_t {
  kFaultFollowerState = 1u << 0,  ///< follower state missing, repeated, stale, faulted or not finite
  kFaultBaseState = 1u << 1,      ///< base state missing, stale or faulted
  kFaultLink = 1u << 3,           ///< no fresh command for more than T2
  kFaultSolver = 1u << 4,         ///< the HQP rejected its problem
  kFaultTorque = 1u << 5,         ///< a non-finite torque command was caught
  kFaultWrite = 1u << 6,          ///< a device refused a command
  kFaultOverrun = 1u << 7,        ///< more late ticks in a row than the overrun limit
  /// The follower arm was handed to its own holding when its state could not be trusted; it
  /// stays there until a recovery re-takes it (the operator's engage, once its state is good).
  kFaultFollowerReleased = 1u << 8,
  /// A device refused its recovery kRecoveryAttempts times in a row: it needs a person (the
  /// robot's output names it and why); no engage tries again until the robot restarts.
  kFaultNeedsPerson = 1u << 9,
};

/// The faults a recovery may clear (the devices' own, and the released follower).
inline constexpr std::uint32_t kRecoverableFaults = kFaultFollowerState | kFaultBaseState | kFaultFollowerReleased;
/// Recoveries a device may refuse in a row before it needs a person.
inline constexpr int kRecoveryAttempts = 3;

}  // namespace teleloco::exec
