#pragma once
/// @file robot_system.h
/// The robot as the stages of its executive's frame table, over HAL devices only:
///   read (follower arm) → base read (its own frame) → link in (command, supervision, the tip
///   reference) → follower arm (HQP + impedance) → base → write → base write → link out (status)
///   → telemetry (decimated).
/// The robot composes the operator's offsets with an anchor it measured itself
/// (OperatorReference), so delay and loss never make the reference jump. Its supervisor follows
/// the graded loss policy (LinkSupervisor): past T1 without a command it holds (the base ramps
/// to zero, the arm holds its pose under impedance, q_d frozen); past T2, or on any fault, it is
/// in the safe state (the same outputs, reported as a fault); once the cause is gone and commands
/// are fresh, nothing moves until the operator re-engages, which anchors anew. One fault has an
/// output of its own: a follower state that cannot be trusted (missing, repeated, stale, faulted,
/// not finite) leaves no loop to close, so the arm is released to its own holding for good.

#include <array>

#include "control/base/mecanum.h"
#include "control/follower/follower_arm.h"
#include "control/interfaces/operator_reference.h"
#include "control/model/data.h"
#include "firmware/executive/frame_table.h"
#include "firmware/telemetry/csv_log_writer.h"
#include "firmware/teleop/robot_faults.h"
#include "firmware/teleop/link_supervisor.h"
#include "firmware/teleop/overrun_watch.h"
#include "firmware/teleop/teleop_settings.h"
#include "firmware/teleop/teleop_util.h"
#include "hal/arm.h"
#include "hal/base.h"
#include "hal/link.h"

namespace teleloco::exec {

/// What one recovery did (RobotSystem::recover), for the program's output.
struct RecoveryReport {
  bool base = false;           ///< the base was recovered
  bool follower = false;       ///< the follower arm was recovered and re-taken
  const char* refused = "";    ///< the error of a device that refused ("" if none did)
  bool needs_person = false;   ///< that device has now refused kRecoveryAttempts times
};

struct RobotDevices {
  hal::Arm& follower;
  hal::Base& base;
  hal::RobotLink& link;
};

/// Optional source of extra telemetry from outside the loop's own knowledge (the simulator's
/// ground truth); it must be allocation-free.
class TruthSource {
 public:
  virtual ~TruthSource() = default;
  virtual void fill(TelemetryRecord& record) const = 0;
  /// True once the run should end (an experiment's referee is done).
  virtual bool finished() const = 0;
};

class RobotSystem {
 public:
  static constexpr std::size_t kTasks = 9;
  using Table = std::array<FrameTask<RobotSystem>, kTasks>;

  /// Checks the settings (throws std::invalid_argument).
  RobotSystem(const Model& model, const RobotSettings& settings, const RobotDevices& devices, TelemetryRing& ring,
              const TruthSource* truth = nullptr);

  /// Configures and activates every device, reads the first states and anchors every
  /// controller there (throws std::runtime_error naming the device that failed).
  void start();
  /// Deactivates the devices (their outputs go safe).
  void stop();

  /// The frame table (1 ms base tick). The base's bus exchange has a frame of its own, every
  /// base_divider ticks (a CAN bus cannot cycle four drives at 1 kHz: docs/protocols.md §2.4);
  /// its control (limiter, kinematics, odometry) runs every tick on the newest measurement.
  static Table frameTable(int base_divider = 1);

  // --- the stages ---
  void readDevices(hal::Nanoseconds now);
  void readBase(hal::Nanoseconds now);
  void receiveCommand(hal::Nanoseconds now);
  void followerControl(hal::Nanoseconds now);
  void baseControl(hal::Nanoseconds now);
  void writeDevices(hal::Nanoseconds now);
  void writeBase(hal::Nanoseconds now);
  void sendStatus(hal::Nanoseconds now);
  void recordTelemetry(hal::Nanoseconds now);

  // --- recovery (between ticks, never in one) ---
  /// True once the operator engaged while the robot had recoverable faults (and none needs a
  /// person): the program then calls recover() between two ticks.
  bool recoveryWanted() const { return recovery_wanted_; }
  /// Recovers every device whose fault may have cleared — the base first, the follower arm last
  /// (it wants a command every period from the moment it is back) — and re-takes the follower at
  /// its measured state, anchored there. Slow and blocking (the devices' own timeouts). After it,
  /// nothing moves until the operator engages again (a new epoch). now: the program's clock.
  RecoveryReport recover(hal::Nanoseconds now);

  // --- what the executive asks ---
  bool finished() const { return truth_ && truth_->finished(); }
  /// Between ticks: waits for room in the telemetry ring when told to (lockstep simulation, where
  /// waiting costs no simulated time), so no record is ever dropped there.
  void idle();
  void setWaitForTelemetry(bool wait) { wait_for_telemetry_ = wait; }

  std::uint32_t faults() const { return faults_; }          ///< present in the last tick
  std::uint32_t faultsSeen() const { return faults_seen_; } ///< since start
  hal::LinkState linkState() const { return supervisor_.state(); }
  /// True while the operator's commands move the robot.
  bool moving() const { return moving_; }
  std::uint64_t droppedRecords() const { return dropped_; }
  ControlMode controlMode() const { return command_.control_mode == 1 ? ControlMode::kManipulation : ControlMode::kLocomotion; }
  std::uint32_t anchoredEpoch() const { return anchored_epoch_; }
  const Data& followerData() const { return follower_data_; }
  const FollowerArm& followerArm() const { return follower_; }
  const TipReference& tipReference() const { return reference_.reference(); }
  const Vec3& odometry() const { return odometry_; }
  const hal::BaseCommand& baseCommand() const { return base_command_; }

 private:
  void fault(bool ok, std::uint32_t bit) { if (!ok) faults_now_ |= bit; }

  const Model& model_;
  RobotSettings settings_;
  RobotDevices devices_;
  TelemetryRing& ring_;
  const TruthSource* truth_;

  // Measured.
  hal::ArmState follower_state_{};
  hal::BaseState base_state_{};
  SequenceWatch follower_sequence_;
  bool watches_started_ = false;  ///< the sequence watch and the link supervisor, at the first tick
  bool base_ok_ = true;   ///< of the newest base exchange (its own frame)
  hal::Nanoseconds last_tick_ = -1;
  double dt_ = 1e-3;

  // The operator's commands.
  LinkSupervisor supervisor_;
  OverrunWatch overruns_;
  hal::LinkCommand command_{};
  bool have_command_ = false;
  std::uint32_t anchored_epoch_ = 0;
  bool epoch_spent_ = false;  ///< the anchored epoch's motion was interrupted: only a new one moves
  bool moving_ = false;
  bool follower_released_ = false;  ///< the arm holds itself: no torque is computed until a recovery
  bool recovery_wanted_ = false;
  int base_refusals_ = 0;      ///< recoveries refused in a row
  int follower_refusals_ = 0;
  bool needs_person_ = false;
  OperatorReference reference_;

  // The follower and the base.
  Data follower_data_{};
  FollowerArm follower_;
  hal::ArmCommand follower_command_{};
  BaseTwistLimiter base_limiter_;
  hal::BaseCommand base_command_{};
  Vec3 odometry_ = Vec3::Zero();
  Vec3 measured_twist_ = Vec3::Zero();

  std::uint32_t faults_now_ = 0;
  std::uint32_t faults_ = 0;
  std::uint32_t faults_seen_ = 0;
  std::uint64_t dropped_ = 0;
  bool wait_for_telemetry_ = false;
};

}  // namespace teleloco::exec
