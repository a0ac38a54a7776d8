#pragma once
/// @file station_system.h
/// The operator's station as the stages of its executive's frame table, over HAL devices only:
///   read (leader arm, keys) → 3D mouse (50 Hz) | leader arm → link (status in, command out) →
///   write (leader torque).
/// The station sends the operator's motion as offsets since an anchoring (hal/link.h): it never
/// needs the follower's pose. Its supervisor follows the graded loss policy on its own clock:
/// past T2 without a status, or with its own input faulty, the leader is gravity compensated and
/// the mouse ignored; once the robot answers again nothing moves until the operator presses the
/// engage key, which starts a new anchoring.

#include <array>

#include "control/follower/torque_safety.h"
#include "control/interfaces/arm_teleoperation.h"
#include "control/interfaces/debounced_button.h"
#include "control/interfaces/mouse_teleoperation.h"
#include "control/model/data.h"
#include "firmware/executive/frame_table.h"
#include "firmware/teleop/link_supervisor.h"
#include "firmware/teleop/overrun_watch.h"
#include "firmware/teleop/teleop_settings.h"
#include "firmware/teleop/teleop_util.h"
#include "hal/arm.h"
#include "hal/keyboard.h"
#include "hal/link.h"
#include "hal/mouse.h"

namespace teleloco::exec {

/// The station's fault bits, present this tick (they clear when the cause does).
enum StationFault : std::uint32_t {
  kStationFaultLeader = 1u << 0,   ///< leader state missing, repeated, stale, faulted or not finite
  kStationFaultMouse = 1u << 1,    ///< mouse read failed, faulted, or its stamp in the future / backwards
  kStationFaultKeys = 1u << 2,     ///< likewise for the keys
  kStationFaultTorque = 1u << 3,   ///< the leader's safety stage caught a non-finite torque
  kStationFaultWrite = 1u << 4,    ///< the leader refused its command
  kStationFaultLink = 1u << 5,     ///< the link refused a command
  kStationFaultOverrun = 1u << 6,  ///< more late ticks in a row than the overrun limit (OverrunWatch)
};

struct StationDevices {
  hal::StationLink& link;
  /// Mode keys (arm interface) and the engage key (both). Optional: without it the station stays
  /// in its initial mode and cannot re-engage after a loss.
  hal::Keyboard* keys = nullptr;
  hal::Mouse* mouse = nullptr;     ///< with OperatorInterface::kMouse
  hal::Arm* leader = nullptr;      ///< with OperatorInterface::kArm
};

class StationSystem {
 public:
  static constexpr std::size_t kTasks = 5;
  using Table = std::array<FrameTask<StationSystem>, kTasks>;

  /// Checks the settings and the devices it needs (throws std::invalid_argument).
  StationSystem(const Model& model, const StationSettings& settings, const StationDevices& devices);

  /// Configures and activates every device, reads the first states and anchors (throws
  /// std::runtime_error naming the device that failed).
  void start();
  /// Deactivates the devices (their outputs go safe).
  void stop();

  static Table frameTable();

  // --- the stages ---
  void readDevices(hal::Nanoseconds now);
  void mouseInterface(hal::Nanoseconds now);
  void armInterface(hal::Nanoseconds now);
  void exchange(hal::Nanoseconds now);
  void writeDevices(hal::Nanoseconds now);

  bool finished() const { return false; }
  void idle() {}

  /// What the operator is shown: the worse of the station's own view and the robot's report.
  hal::LinkState operatorState() const { return operator_state_; }
  std::uint32_t faults() const { return faults_; }        ///< present this tick
  std::uint32_t faultsSeen() const { return faults_seen_; }
  std::uint32_t epoch() const { return epoch_; }
  bool engagePending() const { return engage_pending_; }

  /// True once the operator pressed engage while the leader arm was faulted (its reflex, its state
  /// lost): the program then calls recover() between two ticks.
  bool recoveryWanted() const { return recovery_wanted_; }
  /// Recovers the leader arm (hal::Device::recover: its reflex reset, torque control again) and
  /// re-takes it at its measured state; the same press then engages the robot as soon as the
  /// station may (within T2). Slow and blocking: never in a tick. False, with the leader's error
  /// in `why`, if it would not come back.
  bool recover(hal::Nanoseconds now, const char*& why);
  const hal::LinkStatus& robotStatus() const { return status_; }
  /// Since the newest status from the robot arrived [ns].
  hal::Nanoseconds statusAge(hal::Nanoseconds now) const { return supervisor_.age(now); }
  const hal::LinkCommand& lastCommand() const { return command_; }
  ControlMode controlMode() const;
  const hal::ArmCommand& leaderCommand() const { return leader_command_; }

 private:
  void fault(bool ok, std::uint32_t bit) { if (!ok) faults_now_ |= bit; }
  /// A new anchoring: a new epoch, the offsets from their origin.
  void restartEpoch();
  bool engaged() const { return operator_state_ == hal::LinkState::kLive; }

  const Model& model_;
  StationSettings settings_;
  StationDevices devices_;

  hal::ArmState leader_state_{};
  hal::MouseState mouse_state_{};
  hal::KeyState key_state_{};
  SequenceWatch leader_sequence_;
  bool watches_started_ = false;  ///< the sequence watch and the link supervisor, at the first tick
  hal::Nanoseconds last_mouse_stamp_ = 0;
  hal::Nanoseconds last_key_stamp_ = 0;
  bool mouse_ok_ = true;  ///< of the newest mouse sample (50 Hz): its fault lasts until the next

  MouseTeleoperation mouse_;
  std::array<DebouncedButton, 2> mouse_buttons_;
  ArmTeleoperation arm_;
  std::array<DebouncedButton, hal::kKeyCount> keys_;
  Data leader_data_{};
  TorqueSafety leader_safety_;
  hal::ArmCommand leader_command_{};
  double dt_ = 1e-3;
  hal::Nanoseconds last_tick_ = -1;

  LinkSupervisor supervisor_;
  hal::LinkStatus status_{};
  bool have_status_ = false;
  hal::LinkCommand command_{};
  std::uint32_t epoch_ = 1;
  bool engage_pending_ = true;   ///< start-up is an engagement: the first epoch carries the flag
  hal::Nanoseconds engage_started_ = 0;  ///< when the pending engagement began (it lapses after T2)
  OverrunWatch overruns_;
  bool leader_ok_ = true;  ///< the newest leader state can be trusted (the model is its)
  bool recovery_wanted_ = false;
  hal::Nanoseconds engage_after_recovery_until_ = -1;  ///< a recovery's engage, still to be made
  bool engage_key_ = false;      ///< the engage key's rising edge this tick
  hal::LinkState operator_state_ = hal::LinkState::kAwaitingEngage;

  std::uint32_t faults_now_ = 0;   ///< gathered during the tick
  std::uint32_t faults_ = 0;       ///< of the last complete tick
  std::uint32_t faults_seen_ = 0;
};

}  // namespace teleloco::exec
