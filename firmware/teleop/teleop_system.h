#pragma once
/// @file teleop_system.h
/// The teleoperation system's tick, as the stages of the executive's frame table, over HAL
/// devices only (the simulation and the robot plug in the same way):
///   read → 3D mouse (50 Hz) | leader arm → send the command over the link → follower arm
///   (HQP + impedance) → base → write → telemetry (decimated).
/// A supervisor in the stages drives every fault to the safe state: the base's twist ramps to
/// zero, the follower holds its pose under impedance (q_d frozen), the leader is gravity
/// compensated. Faults latch until restart.

#include <array>

#include "control/base/mecanum.h"
#include "control/follower/follower_arm.h"
#include "control/interfaces/arm_teleoperation.h"
#include "control/interfaces/debounced_button.h"
#include "control/interfaces/mouse_teleoperation.h"
#include "firmware/executive/frame_table.h"
#include "firmware/telemetry/csv_log_writer.h"
#include "firmware/teleop/teleop_settings.h"
#include "hal/arm.h"
#include "hal/base.h"
#include "hal/keyboard.h"
#include "hal/link.h"
#include "hal/mouse.h"

namespace teleloco::exec {

/// The supervisor's fault bits (latched).
enum SupervisorFault : std::uint32_t {
  kFaultFollowerState = 1u << 0,  ///< follower arm state missing, stale or not finite
  kFaultBaseState = 1u << 1,
  kFaultOperatorInput = 1u << 2,  ///< mouse / keys / leader arm state missing or stale
  kFaultLink = 1u << 3,           ///< no fresh command over the leader–follower link
  kFaultSolver = 1u << 4,         ///< the HQP rejected its problem
  kFaultTorque = 1u << 5,         ///< a non-finite torque command was caught
  kFaultWrite = 1u << 6,          ///< a device refused a command
};

struct TeleopDevices {
  hal::Arm& follower;
  hal::Base& base;
  hal::LeaderFollowerLink& link;
  hal::Mouse* mouse = nullptr;       ///< with OperatorInterface::kMouse
  hal::Keyboard* keys = nullptr;     ///< with OperatorInterface::kArm
  hal::Arm* leader = nullptr;        ///< with OperatorInterface::kArm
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

class TeleopSystem {
 public:
  static constexpr std::size_t kTasks = 10;
  using Table = std::array<FrameTask<TeleopSystem>, kTasks>;

  /// Checks the settings and the devices it needs (throws std::invalid_argument).
  TeleopSystem(const Model& model, const TeleopSettings& settings, const TeleopDevices& devices,
               TelemetryRing& ring, const TruthSource* truth = nullptr);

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
  void mouseInterface(hal::Nanoseconds now);
  void armInterface(hal::Nanoseconds now);
  void sendCommand(hal::Nanoseconds now);
  void followerControl(hal::Nanoseconds now);
  void baseControl(hal::Nanoseconds now);
  void writeDevices(hal::Nanoseconds now);
  void writeBase(hal::Nanoseconds now);
  void recordTelemetry(hal::Nanoseconds now);

  // --- what the executive asks ---
  bool finished() const { return truth_ && truth_->finished(); }
  /// Between ticks: waits for room in the telemetry ring when told to (lockstep simulation, where
  /// waiting costs no simulated time), so no record is ever dropped there.
  void idle();
  void setWaitForTelemetry(bool wait) { wait_for_telemetry_ = wait; }

  std::uint32_t faults() const { return faults_; }
  std::uint64_t droppedRecords() const { return dropped_; }
  ControlMode controlMode() const;
  const Data& followerData() const { return follower_data_; }
  const FollowerArm& followerArm() const { return follower_; }
  const Vec3& odometry() const { return odometry_; }

 private:
  void supervise(bool ok, std::uint32_t fault);
  double tickSeconds(hal::Nanoseconds now);

  const Model& model_;
  TeleopSettings settings_;
  TeleopDevices devices_;
  TelemetryRing& ring_;
  const TruthSource* truth_;

  // Measured this tick.
  hal::ArmState follower_state_{};
  hal::ArmState leader_state_{};
  hal::BaseState base_state_{};
  hal::MouseState mouse_state_{};
  hal::KeyState key_state_{};
  std::uint64_t last_follower_sequence_ = 0;

  // The operator's side.
  MouseTeleoperation mouse_;
  std::array<DebouncedButton, 2> mouse_buttons_;
  ArmTeleoperation arm_;
  std::array<DebouncedButton, 3> keys_;
  Data leader_data_{};
  hal::ArmCommand leader_command_{};
  std::uint32_t link_sequence_ = 0;

  // The follower's side.
  hal::LinkMessage command_{};           ///< the newest command received
  hal::Nanoseconds command_time_ = 0;    ///< when it arrived
  bool have_command_ = false;
  Data follower_data_{};
  FollowerArm follower_;
  TipReference tip_reference_{};
  hal::ArmCommand follower_command_{};
  BaseTwistLimiter base_limiter_;
  hal::BaseCommand base_command_{};
  Vec3 odometry_ = Vec3::Zero();
  hal::Nanoseconds last_tick_ = -1;
  double dt_ = 1e-3;

  std::uint32_t faults_ = 0;
  std::uint64_t dropped_ = 0;
  bool wait_for_telemetry_ = false;
};

}  // namespace teleloco::exec
