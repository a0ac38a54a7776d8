// The station and the robot, each on its own executive, over the in-process link and fake
// devices, ticked in lockstep: start-up engagement, the mouse and the arm pipelines end to end,
// the supervisor of each side (fault bits, stamps, sequences, overruns, the leader's safety
// stage, wind-up), the graded loss policy and its recovery, anchoring under delay, and no
// allocation.
#include <gtest/gtest.h>

#include <cmath>

#include "control/hqp/tasks.h"
#include "control/model/dynamics.h"
#include "control/model/kinematics.h"
#include "firmware/executive/executive.h"
#include "firmware/teleop/robot_system.h"
#include "firmware/teleop/station_system.h"
#include "hal/linux/realtime_clock.h"
#include "sim_hal/devices/loopback_link.h"
#include "tests/firmware/fake_devices.h"
#include "tests/support/alloc_guard.h"
#include "tests/support/panda.h"

namespace teleloco::exec {
namespace {

const VecN kQ0 = (VecN() << 0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785).finished();
constexpr hal::Nanoseconds kMs = hal::kMillisecond;

using RobotExec = Executive<RobotSystem, RobotSystem::kTasks>;
using StationExec = Executive<StationSystem, StationSystem::kTasks>;

class TeleopPairTest : public ::testing::Test {
 protected:
  TeleopPairTest() : model_(test::pandaModel()), follower_(clock_), base_(clock_), leader_(clock_) {
    setArm(follower_, kQ0);
    setArm(leader_, kQ0);
    Data data;
    forwardKinematics(model_, data, kQ0);
    computeGravity(model_, data);
    // The measured torque is gravity's, so the first command starts where the arm is.
    for (int i = 0; i < 7; ++i) {
      follower_.state.tau_measured[std::size_t(i)] = data.g(i);
      leader_.state.tau_measured[std::size_t(i)] = data.g(i);
    }
    gravity_ = data.g;
    pivot_ = data.oMtip;
  }

  static void setArm(test::FakeArm& arm, const VecN& q) {
    for (int i = 0; i < 7; ++i) arm.state.q[std::size_t(i)] = q(i);
  }

  void make(OperatorInterface interface, int latency = 1, const RobotSettings& robot = {}) {
    if (station_) station_->stop();  // a second composition in one test: the devices start again
    if (robot_) robot_->stop();
    station_settings_.interface = interface;
    station_settings_.pivot.pose = pivot_;
    link_ = std::make_unique<sim::LoopbackLink>(latency);
    StationDevices station{link_->station(), with_keys_ ? &keys_ : nullptr, &mouse_,
                           interface == OperatorInterface::kArm ? &leader_ : nullptr};
    station_ = std::make_unique<StationSystem>(model_, station_settings_, station);
    robot_ = std::make_unique<RobotSystem>(model_, robot, RobotDevices{follower_, base_, link_->robot()}, *ring_);
    station_->start();
    robot_->start();
    station_exec_ = std::make_unique<StationExec>(clock_, *station_, StationSystem::frameTable(), kMs, &hal::monotonicNow);
    robot_exec_ = std::make_unique<RobotExec>(clock_, *robot_, RobotSystem::frameTable(base_divider_), kMs,
                                              &hal::monotonicNow);
  }

  void tick(hal::Nanoseconds step = kMs) {
    station_exec_->tick();
    if (station_->recoveryWanted()) {  // between ticks, as the station program does
      const char* why = "";
      station_recovered_ += station_->recover(clock_.now(), why) ? 1 : 0;
    }
    robot_exec_->tick();
    // Between ticks, as the robot program does: a recovery the operator's engage asked for.
    if (robot_->recoveryWanted()) {
      last_recovery_ = robot_->recover(clock_.now());
      clock_.now_ += recovery_time_;  // the devices' own time to come back, nothing ticks meanwhile
      ++recoveries_;
    }
    clock_.now_ += step;
    TelemetryRecord r;
    while (ring_->pop(r)) last_record_ = r;
  }
  void run(int ticks) {
    for (int k = 0; k < ticks; ++k) tick();
  }
  /// Presses and releases a mouse button (debounced: held 100 ms, released 100 ms).
  void clickMouse(int button) {
    mouse_.state.buttons[std::size_t(button)] = true;
    run(100);
    mouse_.state.buttons[std::size_t(button)] = false;
    run(100);
  }
  void pressKey(hal::Key key) {
    keys_.state.held = std::uint8_t(1u << key);
    keys_.state.stamp = clock_.now();
    run(100);
    keys_.state.held = 0;
    keys_.state.stamp = clock_.now();
    run(100);
  }
  VecN followerTau() const { return Eigen::Map<const VecN>(follower_.command.tau.data()); }
  VecN leaderTau() const { return Eigen::Map<const VecN>(leader_.command.tau.data()); }
  /// Runs until the robot's link state is `state` (at most `limit` ticks); returns the ticks taken.
  int ticksUntil(hal::LinkState state, int limit) {
    for (int k = 1; k <= limit; ++k) {
      tick();
      if (robot_->linkState() == state) return k;
    }
    return -1;
  }

  Model model_;
  test::FakeClock clock_;
  test::FakeArm follower_;
  test::FakeBase base_;
  test::FakeArm leader_;
  test::FakeMouse mouse_;
  test::FakeKeyboard keys_;
  Pose pivot_;
  VecN gravity_;
  int base_divider_ = 1;
  bool with_keys_ = true;
  StationSettings station_settings_;
  std::unique_ptr<sim::LoopbackLink> link_;
  std::unique_ptr<TelemetryRing> ring_ = std::make_unique<TelemetryRing>();
  std::unique_ptr<StationSystem> station_;
  std::unique_ptr<RobotSystem> robot_;
  std::unique_ptr<StationExec> station_exec_;
  std::unique_ptr<RobotExec> robot_exec_;
  TelemetryRecord last_record_{};
  RecoveryReport last_recovery_{};
  int recoveries_ = 0;
  hal::Nanoseconds recovery_time_ = 0;
  int station_recovered_ = 0;
};

TEST_F(TeleopPairTest, StartsAnchoredEngagesByItselfAndTheFirstTorqueIsGravity) {
  make(OperatorInterface::kMouse);
  tick();
  const VecN tau = followerTau();
  // No torque step at start: the command starts from the measured torque (gravity's here) and
  // moves at most the torque-rate limit times one tick (1000 N·m/s · 1 ms).
  EXPECT_LE((tau - gravity_).cwiseAbs().maxCoeff(), 1.0 + 1e-9);
  run(9);
  // Start-up is an engagement: the first epoch carries the flag, the robot anchors and confirms.
  EXPECT_EQ(robot_->linkState(), hal::LinkState::kLive);
  EXPECT_TRUE(robot_->moving());
  EXPECT_EQ(station_->operatorState(), hal::LinkState::kLive);
  EXPECT_FALSE(station_->engagePending());
  EXPECT_EQ(robot_->anchoredEpoch(), station_->epoch());
  run(40);
  EXPECT_EQ(follower_.writes, 50);
  EXPECT_EQ(robot_->faultsSeen(), 0u);
  EXPECT_EQ(station_->faultsSeen(), 0u);
}

// The bring-ups between start() and the first tick take time (the base's about 0.2 s): that is
// no device's silence.
TEST_F(TeleopPairTest, TimeSpentBringingUpIsNotAStaleState) {
  make(OperatorInterface::kArm);
  keys_.state.stamp = clock_.now() + 300 * kMs;
  clock_.now_ += 300 * kMs;
  follower_.frozen = true;  // the first tick finds the state start() read
  follower_.frozen_stamp = clock_.now();
  leader_.frozen = true;
  leader_.frozen_stamp = clock_.now();
  tick();
  EXPECT_EQ(robot_->faults(), 0u);
  EXPECT_EQ(station_->faults(), 0u);
  follower_.frozen = leader_.frozen = false;
  run(20);
  EXPECT_EQ(robot_->faultsSeen(), 0u);
  EXPECT_EQ(station_->faultsSeen(), 0u);
}

// A robot that comes up later than T2 after the station (its bring-up takes a while) still finds
// the station's start-up engagement, and engages: the station waits for its first status, and says
// it engages only once it hears the robot (a keyless station could not engage again).
TEST_F(TeleopPairTest, ARobotThatComesUpLateStillEngagesWithTheStartUpEngagement) {
  with_keys_ = false;
  station_settings_.initial_mode = ControlMode::kManipulation;
  make(OperatorInterface::kArm, 5);
  for (int k = 0; k < 500; ++k) {  // the station alone for 500 ms
    station_exec_->tick();
    clock_.now_ += kMs;
  }
  EXPECT_TRUE(station_->engagePending()) << "start-up's engagement waits for the robot";
  run(300);
  EXPECT_TRUE(robot_->moving());
  EXPECT_EQ(robot_->linkState(), hal::LinkState::kLive);
  EXPECT_EQ(station_->operatorState(), hal::LinkState::kLive);
  EXPECT_FALSE(station_->engagePending());
}

// The bring-up order (issue 22, §5): the drives watch the controller's heartbeat from the base's
// activation on, and only the loop sends it; an arm that takes 150 ms to configure must not fall
// between the two (their consumer time is 100 ms): it is configured before the base comes up.
TEST_F(TeleopPairTest, ASlowArmIsConfiguredBeforeTheBaseStartsBeingWatched) {
  follower_.on_configure = [this] { clock_.now_ += 150 * kMs; };
  make(OperatorInterface::kMouse);
  tick();
  ASSERT_GE(base_.activated_at, 0);
  ASSERT_GE(base_.first_write_at, 0);
  std::printf("the base's first command %.0f ms after its activation (the arm took 150 ms)\n",
              hal::toSeconds(base_.first_write_at - base_.activated_at) * 1e3);
  EXPECT_LT(base_.first_write_at - base_.activated_at, 100 * kMs);
  EXPECT_EQ(robot_->faultsSeen(), 0u);
}

TEST_F(TeleopPairTest, TheBaseExchangesInItsOwnSlowerFrame) {
  base_divider_ = 5;
  make(OperatorInterface::kMouse);
  mouse_.state.axes[0] = 350.0;
  const int reads = base_.reads, writes = base_.writes;
  run(1000);
  EXPECT_EQ(base_.reads - reads, 200) << "every 5th tick of 1000";
  EXPECT_EQ(base_.writes - writes, 200);
  EXPECT_EQ(robot_->faultsSeen(), 0u);
  for (double w : base_.command.wheel_velocity) EXPECT_GT(w, 1.0) << "the control ran on";
}

TEST_F(TeleopPairTest, MouseDrivesTheBaseInLocomotionAndTheButtonSwitchesMode) {
  make(OperatorInterface::kMouse);
  mouse_.state.axes[0] = 350.0;  // full forward
  run(1000);
  EXPECT_EQ(robot_->controlMode(), ControlMode::kLocomotion);
  for (double w : base_.command.wheel_velocity) EXPECT_GT(w, 1.0);
  EXPECT_GT(robot_->odometry().x(), 0.1);

  mouse_.state.axes[0] = 0.0;
  const std::uint32_t epoch = station_->epoch();
  clickMouse(0);
  EXPECT_EQ(station_->controlMode(), ControlMode::kManipulation);
  EXPECT_EQ(robot_->controlMode(), ControlMode::kManipulation);
  EXPECT_EQ(station_->epoch(), epoch + 1) << "entering manipulation is a new anchoring";
  EXPECT_EQ(robot_->anchoredEpoch(), epoch + 1);
  EXPECT_EQ(last_record_.control_mode, 1);

  // In manipulation the base ramps to zero and a deflection moves the tip reference.
  run(2000);
  for (double w : base_.command.wheel_velocity) EXPECT_NEAR(w, 0.0, 1e-12);
  const double before = robot_->tipReference().pose.p.z();
  mouse_.state.axes[2] = 350.0;  // along the tip's own z axis
  run(300);
  EXPECT_GT(std::abs(robot_->tipReference().pose.p.z() - before), 0.01);
  EXPECT_EQ(robot_->faultsSeen(), 0u);
}

// A stale follower state leaves no loop to close: the arm is released to its own holding with the
// last good torque, for good (the state coming back does not take it again), and the base ramps
// to rest. The CI once saw why: a world that stalled for 100 ms and went on got, before this,
// torques computed for the pose before the stall and swung the arm into its joint limits.
TEST_F(TeleopPairTest, AStaleFollowerStateReleasesTheArmForGoodAndStopsTheBase) {
  make(OperatorInterface::kMouse);
  mouse_.state.axes[1] = 350.0;  // drive sideways
  run(1000);
  ASSERT_GT(std::abs(base_.command.wheel_velocity[0]), 1.0);
  follower_.frozen = true;  // the driver stops delivering
  follower_.frozen_stamp = clock_.now();
  run(50);
  EXPECT_EQ(robot_->faults() & kFaultFollowerState, 0u) << "within the stale timeout";
  EXPECT_FALSE(follower_.command.release);
  const hal::JointArray last_good = follower_.command.tau;
  run(2);
  EXPECT_NE(robot_->faults() & kFaultFollowerState, 0u);
  EXPECT_TRUE(follower_.command.release) << "released on the tick the state failed";
  EXPECT_EQ(follower_.command.tau, last_good) << "no torque from a state that cannot be trusted";
  follower_.frozen = false;  // the states come back: the arm stays with its own holding
  double previous = std::abs(base_.command.wheel_velocity[0]);
  for (int k = 0; k < 2000; ++k) {
    tick();
    ASSERT_TRUE(follower_.command.release);
    ASSERT_EQ(follower_.command.tau, last_good);
    const double now = std::abs(base_.command.wheel_velocity[0]);
    EXPECT_LE(now, previous + 1e-12);  // ramps down, never up
    previous = now;
  }
  EXPECT_NEAR(previous, 0.0, 1e-12);
  EXPECT_EQ(robot_->faults() & kFaultFollowerState, 0u) << "the state's own fault clears with its cause";
  EXPECT_NE(robot_->faults() & kFaultFollowerReleased, 0u) << "the release does not";
  EXPECT_FALSE(robot_->moving());
  EXPECT_EQ(last_record_.holding, 1);
}

// The review found the arm's and the base's own fault bits never read.
TEST_F(TeleopPairTest, TheArmsAndTheBasesOwnFaultBitsAreFaults) {
  make(OperatorInterface::kMouse);
  run(100);
  ASSERT_EQ(robot_->faults(), 0u);
  follower_.state.faults = hal::kFaultDriveError;  // e.g. the arm's reflex
  tick();
  EXPECT_NE(robot_->faults() & kFaultFollowerState, 0u);
  EXPECT_FALSE(robot_->moving());
  follower_.state.faults = 0;
  base_.fault_bits = hal::kFaultDriveError;  // an EMCY
  run(2);
  EXPECT_NE(robot_->faults() & kFaultBaseState, 0u);
  EXPECT_EQ(robot_->faults() & kFaultFollowerState, 0u) << "faults clear with their cause";
  EXPECT_NE(robot_->faults() & kFaultFollowerReleased, 0u) << "but an arm released stays released";
}

// Recovery without a restart (issue 22, §4): once the cause has cleared, the operator's engage
// brings the robot back — the base's drives reset and enabled, the released follower re-taken at
// its measured state — and a second engage (a new epoch) moves again, without a step.
TEST_F(TeleopPairTest, AnEngageRecoversTheBaseAndTheReleasedFollowerOnceTheCauseHasCleared) {
  recovery_time_ = 150 * kMs;  // a base's fault reset and re-enable over CAN takes about that
  make(OperatorInterface::kMouse);
  mouse_.state.axes[1] = 350.0;  // drive sideways
  run(500);
  ASSERT_TRUE(robot_->moving());
  follower_.state.faults = hal::kFaultDriveError;  // the arm's reflex
  base_.fault_bits = hal::kFaultDriveError;        // and an EMCY, latched in the drive
  const int to_safe = ticksUntil(hal::LinkState::kLost, 10);
  std::printf("faults: the robot in its safe state after %d ms\n", to_safe);
  EXPECT_EQ(to_safe, 1);
  EXPECT_TRUE(follower_.command.release);
  run(100);  // the faults' causes clear now (the fakes clear them when recovered)
  EXPECT_NE(robot_->faults() & kFaultFollowerReleased, 0u);
  EXPECT_EQ(station_->operatorState(), hal::LinkState::kLost) << "the operator sees the robot's safe state";

  // The engage: a recovery, between two ticks, then live at the flag still held.
  keys_.state.held = std::uint8_t(1u << hal::kKeyEngage);
  keys_.state.stamp = clock_.now();
  const hal::Nanoseconds pressed = clock_.now();
  hal::Nanoseconds live_at = -1;
  for (int k = 0; k < 400 && live_at < 0; ++k) {
    tick();
    if (robot_->linkState() == hal::LinkState::kLive) live_at = clock_.now();
  }
  keys_.state.held = 0;
  keys_.state.stamp = clock_.now();
  ASSERT_GE(live_at, 0) << "the robot did not come back";
  std::printf("recovered: live %.0f ms after the engage key went down (its debounce included)\n",
              hal::toSeconds(live_at - pressed) * 1e3);
  EXPECT_EQ(recoveries_, 1);
  EXPECT_TRUE(last_recovery_.base);
  EXPECT_TRUE(last_recovery_.follower);
  EXPECT_EQ(base_.recoveries, 1);
  EXPECT_EQ(follower_.recoveries, 1);
  EXPECT_EQ(robot_->faults(), 0u);
  EXPECT_FALSE(follower_.command.release) << "the follower is re-taken";
  // The first torque after the re-take starts from the measured one (the rate limit's reach).
  const Eigen::Map<const VecN> measured(follower_.state.tau_measured.data());
  EXPECT_LE((followerTau() - measured).cwiseAbs().maxCoeff(), 1000.0 * hal::toSeconds(live_at - pressed) + 1e-9);
  run(200);
  EXPECT_TRUE(robot_->moving());
  EXPECT_GT(std::abs(base_.command.wheel_velocity[0]), 0.1) << "the base drives again";
}

// The station's side (issue 22, §4): a leader arm in reflex puts the station in its safe state
// (the leader gravity compensated, the robot held); one engage recovers the leader, re-takes it
// at its measured state and engages the robot again — no restart.
TEST_F(TeleopPairTest, OneEngageRecoversTheLeaderArmAndEngagesTheRobotAgain) {
  make(OperatorInterface::kArm);
  keys_.state.stamp = clock_.now();
  pressKey(hal::kKeyManipulation);
  run(200);
  ASSERT_TRUE(robot_->moving());
  leader_.state.faults = hal::kFaultDriveError;  // the leader's reflex
  run(50);
  EXPECT_NE(station_->faults() & kStationFaultLeader, 0u);
  EXPECT_EQ(station_->operatorState(), hal::LinkState::kLost);
  EXPECT_FALSE(robot_->moving()) << "the robot follows no faulted station";
  const std::uint32_t epoch = station_->epoch();
  keys_.state.held = std::uint8_t(1u << hal::kKeyEngage);
  keys_.state.stamp = clock_.now();
  run(150);
  keys_.state.held = 0;
  keys_.state.stamp = clock_.now();
  run(100);
  EXPECT_EQ(station_recovered_, 1);
  EXPECT_EQ(leader_.recoveries, 1);
  EXPECT_EQ(station_->faults(), 0u);
  EXPECT_EQ(station_->operatorState(), hal::LinkState::kLive);
  EXPECT_EQ(station_->epoch(), epoch + 1) << "the same press engaged the robot";
  EXPECT_TRUE(robot_->moving());
}

TEST_F(TeleopPairTest, ADeviceThatRefusesItsRecoveryThreeTimesNeedsAPersonAndIsNotTriedAgain) {
  make(OperatorInterface::kMouse);
  run(200);
  base_.fault_bits = hal::kFaultDriveError;
  base_.refuse_recovery = true;
  run(50);
  for (int attempt = 1; attempt <= kRecoveryAttempts + 2; ++attempt) {
    keys_.state.held = std::uint8_t(1u << hal::kKeyEngage);
    keys_.state.stamp = clock_.now();
    run(150);
    keys_.state.held = 0;
    keys_.state.stamp = clock_.now();
    run(150);
  }
  EXPECT_EQ(base_.recoveries, kRecoveryAttempts) << "tried again after it needed a person";
  EXPECT_TRUE(last_recovery_.needs_person);
  EXPECT_NE(std::string(last_recovery_.refused).find("refused"), std::string::npos) << last_recovery_.refused;
  EXPECT_NE(robot_->faults() & kFaultNeedsPerson, 0u);
  EXPECT_NE(station_->robotStatus().faults & kFaultNeedsPerson, 0u) << "the station is told";
  EXPECT_FALSE(robot_->moving());
  EXPECT_EQ(robot_->linkState(), hal::LinkState::kLost);
}

// The review found the mouse and key stamps and the leader's sequence unchecked.
TEST_F(TeleopPairTest, StampsFromTheFutureOrGoingBackAndARepeatedLeaderStateAreFaults) {
  make(OperatorInterface::kMouse);
  run(100);
  mouse_.state.stamp = clock_.now() + 100 * kMs;  // from the future
  run(21);
  EXPECT_NE(station_->faults() & kStationFaultMouse, 0u);
  mouse_.state.stamp = clock_.now();
  run(20);
  EXPECT_EQ(station_->faults() & kStationFaultMouse, 0u);
  keys_.state.stamp = clock_.now();
  run(5);
  keys_.state.stamp = clock_.now() - 100 * kMs;  // older than the last one
  tick();
  EXPECT_NE(station_->faults() & kStationFaultKeys, 0u);

  make(OperatorInterface::kArm);
  keys_.state.stamp = clock_.now();
  run(100);
  ASSERT_EQ(station_->faults(), 0u);
  leader_.repeat = true;  // fresh stamps, the same state again
  run(40);
  EXPECT_EQ(station_->faults() & kStationFaultLeader, 0u) << "a state read twice is jitter, not a fault";
  run(20);
  EXPECT_NE(station_->faults() & kStationFaultLeader, 0u) << "standing still past the stale timeout is";
}

// The review found the leader's safe torque written unguarded: a non-finite leader state made it
// non-finite.
// A non-finite leader state (issue 22, §6): the leader is gravity compensated at its last good
// pose, as the README says — not held at the last torque — and no torque is ever non-finite.
TEST_F(TeleopPairTest, ANonFiniteLeaderStateGravityCompensatesTheLeaderAtItsLastGoodPose) {
  make(OperatorInterface::kArm);
  VecN q = kQ0;
  q(1) += 0.3;  // away from the pivot: the impedance pulls, so its torque differs from gravity's
  setArm(leader_, q);
  run(200);
  ASSERT_EQ(station_->faults(), 0u);
  Data data;
  forwardKinematics(model_, data, q);
  computeGravity(model_, data);
  ASSERT_GT((leaderTau() - data.g).cwiseAbs().maxCoeff(), 1.0) << "the test needs the impedance's pull";
  leader_.state.q[3] = std::nan("");
  run(100);  // the rate limit reaches gravity's torque within it (1000 N·m/s)
  const VecN tau = leaderTau();
  EXPECT_TRUE(tau.allFinite());
  EXPECT_LE((tau - data.g).cwiseAbs().maxCoeff(), 1e-6) << "gravity compensation at the last good pose";
  EXPECT_NE(station_->faults() & kStationFaultLeader, 0u);
  EXPECT_EQ(station_->faultsSeen() & kStationFaultTorque, 0u) << "no non-finite torque was even computed";
  EXPECT_FALSE(robot_->moving()) << "the station reports itself not live: the robot holds";
}

TEST_F(TeleopPairTest, LateTicksBeyondTheOverrunLimitAreTheSafeStateAndRecoverable) {
  RobotSettings robot;
  robot.overrun_limit = 3;
  make(OperatorInterface::kMouse, 1, robot);
  run(100);
  // A late tick: 3 ms since the one before, while the arm streamed its 3 cycles (its ids advance
  // by 3: the loop missed two of them).
  auto lateTick = [this] {
    follower_.sequence += 2;
    tick(3 * kMs);
  };
  for (int k = 0; k < 3; ++k) lateTick();  // three late ticks: tolerated
  tick();
  EXPECT_EQ(robot_->faults() & kFaultOverrun, 0u);
  for (int k = 0; k < 5; ++k) lateTick();  // the fourth in a row is one too many
  EXPECT_NE(robot_->faultsSeen() & kFaultOverrun, 0u);
  EXPECT_FALSE(robot_->moving());
  run(50);
  EXPECT_EQ(robot_->faults(), 0u) << "the cause is gone";
  EXPECT_EQ(robot_->linkState(), hal::LinkState::kAwaitingEngage) << "nothing moves before re-engaging";
  pressKey(hal::kKeyEngage);
  EXPECT_EQ(robot_->linkState(), hal::LinkState::kLive);
  EXPECT_TRUE(robot_->moving());
}

// The station's overrun policy (issue 22, §6; the robot's, OverrunWatch): paced by its leader arm,
// more late ticks in a row than overrun_limit — 3 ms apart while the leader streamed on — are a
// fault: the station's safe state, the robot held; it clears with the next tick on time.
TEST_F(TeleopPairTest, TheStationsLateTicksBeyondItsOverrunLimitAreItsSafeState) {
  station_settings_.overrun_limit = 2;
  make(OperatorInterface::kArm);
  keys_.state.stamp = clock_.now();
  run(100);
  ASSERT_TRUE(robot_->moving());
  auto lateTicks = [this](int n) {  // n ticks that each start 3 ms after the one before
    tick(3 * kMs);
    for (int k = 0; k < n; ++k) {
      leader_.sequence += 2;
      follower_.sequence += 2;
      tick(k + 1 < n ? 3 * kMs : kMs);
    }
  };
  lateTicks(2);
  EXPECT_EQ(station_->faultsSeen() & kStationFaultOverrun, 0u) << "two late ticks are tolerated";
  lateTicks(3);
  EXPECT_NE(station_->faultsSeen() & kStationFaultOverrun, 0u) << "the third in a row is one too many";
  run(2);  // the link's tick of latency
  EXPECT_FALSE(robot_->moving());
  run(50);
  EXPECT_EQ(station_->faults(), 0u) << "the cause is gone";
  EXPECT_FALSE(robot_->moving()) << "nothing moves before re-engaging";
}

// An arm that falls behind its own 1 kHz (an emulated world, docs/hil.md) paces a loop that waits
// for it: ticks 3 ms apart whose ids advance by one each are the arm's slowness, not an overrun of
// the controller's (the state watches judge the arm: within stale_timeout it is acceptable).
TEST_F(TeleopPairTest, ASlowArmPacingTheLoopIsNotAnOverrun) {
  RobotSettings robot;
  robot.overrun_limit = 3;
  make(OperatorInterface::kMouse, 1, robot);
  run(100);
  for (int k = 0; k < 20; ++k) tick(3 * kMs);  // one fresh state per tick, 3 ms apart
  EXPECT_EQ(robot_->faultsSeen(), 0u);
  EXPECT_EQ(robot_->linkState(), hal::LinkState::kLive);
}

TEST_F(TeleopPairTest, AGapPastT1HoldsPastT2IsLostAndTheOperatorReEngagesWithoutAJump) {
  make(OperatorInterface::kMouse);
  clickMouse(0);  // manipulation
  mouse_.state.axes[0] = 300.0;
  run(500);
  ASSERT_TRUE(robot_->moving());
  // 30 ms without commands: holding after 20 ms, then fresh again: awaiting re-engagement.
  link_->commands().dropNext(30);
  const int to_holding = ticksUntil(hal::LinkState::kHolding, 100);
  std::printf("commands lost: the robot held after %d ms\n", to_holding);
  EXPECT_GE(to_holding, 20);
  EXPECT_LE(to_holding, 22);
  EXPECT_FALSE(robot_->moving());
  EXPECT_EQ(ticksUntil(hal::LinkState::kAwaitingEngage, 50) > 0, true);
  const Vec3 held = robot_->tipReference().pose.p;
  run(300);
  EXPECT_EQ(robot_->linkState(), hal::LinkState::kAwaitingEngage);
  EXPECT_LE((robot_->tipReference().pose.p - held).norm(), 1e-12) << "nothing moves until re-engaged";
  EXPECT_EQ(station_->operatorState(), hal::LinkState::kAwaitingEngage) << "the operator is told";

  // 250 ms without commands: lost (the safe state, a fault), the station likewise without statuses.
  pressKey(hal::kKeyEngage);
  ASSERT_EQ(robot_->linkState(), hal::LinkState::kLive);
  link_->commands().dropNext(250);
  link_->statuses().dropNext(250);
  const int to_lost = ticksUntil(hal::LinkState::kLost, 300);
  std::printf("commands lost: the robot was in its safe state after %d ms\n", to_lost);
  EXPECT_GE(to_lost, 200);
  EXPECT_LE(to_lost, 202);
  EXPECT_NE(robot_->faults() & kFaultLink, 0u);
  run(3);  // the station's last status came a tick after the robot's last command
  EXPECT_EQ(station_->operatorState(), hal::LinkState::kLost);
  run(100);
  EXPECT_EQ(robot_->linkState(), hal::LinkState::kAwaitingEngage);
  EXPECT_EQ(robot_->faults(), 0u);

  // Re-engaging anchors at the tip's measured pose (this fake arm never moved: the reference was
  // held at its wind-up bound), and the operator's motion goes on from there without a jump.
  const std::uint32_t epoch = station_->epoch();
  keys_.state.held = std::uint8_t(1u << hal::kKeyEngage);
  keys_.state.stamp = clock_.now();
  double gap_at_anchor = -1.0, largest_step = 0.0;
  Vec3 previous = robot_->tipReference().pose.p;
  for (int k = 0; k < 200; ++k) {
    const std::uint32_t anchored = robot_->anchoredEpoch();
    tick();
    const Vec3 now = robot_->tipReference().pose.p;
    if (robot_->anchoredEpoch() != anchored) {
      gap_at_anchor = (now - robot_->followerData().oMtip.p).norm();
    } else if (gap_at_anchor >= 0.0) {
      largest_step = std::max(largest_step, (now - previous).norm());
    }
    previous = now;
  }
  EXPECT_EQ(robot_->linkState(), hal::LinkState::kLive);
  EXPECT_EQ(station_->epoch(), epoch + 1);
  EXPECT_EQ(robot_->anchoredEpoch(), epoch + 1);
  EXPECT_GE(gap_at_anchor, 0.0) << "it anchored";
  EXPECT_LE(gap_at_anchor, 0.0045) << "at the tip, plus at most the new epoch's first mouse step";
  EXPECT_LE(largest_step, 0.0045) << "one mouse step at most (4 mm at 100 %), no jump";
}

TEST_F(TeleopPairTest, TheLeaderIsGravityCompensatedWhenTheLinkIsLost) {
  make(OperatorInterface::kArm);
  keys_.state.stamp = clock_.now();
  run(300);
  link_->statuses().dropNext(400);
  run(400);
  EXPECT_EQ(station_->operatorState(), hal::LinkState::kLost);
  // Gravity compensation (within the rate limit's reach of it after 200 ms).
  EXPECT_LE((leaderTau() - gravity_).cwiseAbs().maxCoeff(), 1e-6);
}

// Anchoring survives delay: with 50 ms each way and the follower moving, a switch into
// manipulation anchors at the follower's pose as the robot measures it then — the reference
// equals the tip, it does not jump to where the station last saw it.
TEST_F(TeleopPairTest, AModeSwitchUnderFiftyMillisecondsOfDelayMovesNothing) {
  make(OperatorInterface::kMouse, 50);
  run(200);
  ASSERT_TRUE(robot_->moving());
  double largest_gap = 0.0;
  mouse_.state.buttons[0] = true;
  for (int k = 0; k < 400; ++k) {
    if (k == 100) mouse_.state.buttons[0] = false;
    // The arm moves on its own (as it does while the base drives and eq. 15 reconfigures it).
    VecN q = kQ0;
    q(0) += 0.2 * std::sin(0.005 * k);
    setArm(follower_, q);
    const std::uint32_t anchored = robot_->anchoredEpoch();
    tick();
    if (robot_->anchoredEpoch() != anchored) {
      largest_gap = (robot_->tipReference().pose.p - robot_->followerData().oMtip.p).norm();
    }
  }
  EXPECT_EQ(robot_->controlMode(), ControlMode::kManipulation);
  EXPECT_LE(largest_gap, 1e-12) << "the anchor is the tip the robot measured, not a stale one";
}

// The review found wind-up: a blocked tip let the reference run away from the arm.
TEST_F(TeleopPairTest, ABlockedTipKeepsItsReferenceWithinTheWindUpBound) {
  make(OperatorInterface::kMouse);
  clickMouse(0);
  mouse_.state.axes[0] = 350.0;  // push for 5 s; the fake arm never moves
  run(5000);
  const RobotSettings defaults;
  const double error = (robot_->tipReference().pose.p - robot_->followerData().oMtip.p).norm();
  std::printf("after 5 s against a blocked tip: |x_ref - x| = %.4f m (bound %.3f m)\n", error,
              defaults.reference_bounds.position);
  EXPECT_LE(error, defaults.reference_bounds.position + 1e-9);
  EXPECT_GT(error, 0.5 * defaults.reference_bounds.position);
  EXPECT_EQ(last_record_.reference_bounded, 1);
  // Released, the reference does not come back with the stored excess: it stays where it is.
  mouse_.state.axes[0] = 0.0;
  run(500);
  const double after = (robot_->tipReference().pose.p - robot_->followerData().oMtip.p).norm();
  EXPECT_LE(after, defaults.reference_bounds.position + 1e-9);
}

// The review found eq. 7's feed-forward ẋ_d never set: CLIK was a pure P law.
TEST_F(TeleopPairTest, TheReferenceCarriesItsTwistForEq7sFeedForward) {
  make(OperatorInterface::kMouse);
  clickMouse(0);
  mouse_.state.axes[2] = 350.0;  // along the tip's z axis at 100 % once the filter is full
  run(400);
  const MouseMappingSettings mapping;
  const Vec3 along_z = robot_->followerData().oMtip.R.col(2);
  const Vec6& twist = robot_->tipReference().twist;
  EXPECT_NEAR(twist.head<3>().dot(along_z), mapping.step_translation / 0.02, 1e-6);
  EXPECT_NEAR(twist.tail<3>().norm(), 0.0, 1e-9);
  mouse_.state.axes[2] = 0.0;
  run(400);
  EXPECT_NEAR(robot_->tipReference().twist.norm(), 0.0, 1e-12);
}

TEST_F(TeleopPairTest, ALostTransportIsAFaultOnBothSides) {
  make(OperatorInterface::kArm);
  keys_.state.stamp = clock_.now();
  run(100);
  EXPECT_EQ(robot_->faults(), 0u);
  link_->robot().onError();  // the transport is gone: send and receive fail
  run(300);
  EXPECT_NE(robot_->faults() & kFaultLink, 0u);
  EXPECT_EQ(station_->operatorState(), hal::LinkState::kLost);
}

TEST_F(TeleopPairTest, StartUpFailsLoudlyWhenADeviceDoesNotActivate) {
  follower_.fail_activate = true;
  sim::LoopbackLink link;
  RobotSystem robot(model_, RobotSettings{}, RobotDevices{follower_, base_, link.robot()}, *ring_);
  EXPECT_THROW(robot.start(), std::runtime_error);
}

TEST_F(TeleopPairTest, TheArmInterfaceNeedsItsDevices) {
  StationSettings settings;
  settings.interface = OperatorInterface::kArm;
  sim::LoopbackLink link;
  EXPECT_THROW(StationSystem(model_, settings, StationDevices{link.station(), &keys_, &mouse_, nullptr}),
               std::invalid_argument);
}

TEST_F(TeleopPairTest, AStationWithoutKeysStartsInItsInitialModeAndTheHandleDrivesTheTip) {
  with_keys_ = false;
  station_settings_.initial_mode = ControlMode::kManipulation;
  make(OperatorInterface::kArm);
  run(50);
  EXPECT_EQ(robot_->controlMode(), ControlMode::kManipulation);
  EXPECT_TRUE(robot_->moving());
  const Vec3 before = robot_->tipReference().pose.p;
  VecN q = kQ0;
  q(0) += 0.1;  // the operator turns the leader's base joint
  setArm(leader_, q);
  run(100);
  EXPECT_GT((robot_->tipReference().pose.p - before).norm(), 0.02);
  EXPECT_EQ(station_->faultsSeen(), 0u);
  EXPECT_EQ(robot_->faultsSeen(), 0u);
}

// The engage flag never overrides a lost link (issue 22, §3): with every status lost from the
// start (an engagement the robot can never confirm), the station says it does not hear the robot
// (holding past T1, then lost) and the robot stops following it; the leader moved meanwhile moves
// nothing. The robot never moves while the station shows neither live nor engaging (one tick's
// latency).
TEST_F(TeleopPairTest, StatusesLostAfterAnEngageStopTheRobotAndTheLeaderMovesNothing) {
  with_keys_ = false;
  station_settings_.initial_mode = ControlMode::kManipulation;
  make(OperatorInterface::kArm);
  link_->statuses().dropNext(1'000'000);
  int disagreements = 0, moving_ticks = 0;
  bool station_live_before = false;
  for (int k = 0; k < 300; ++k) {
    tick();
    if (robot_->moving()) ++moving_ticks;
    // The robot reads the station's view one tick late (the link's latency).
    if (k > 0 && robot_->moving() && !station_live_before) ++disagreements;
    station_live_before = station_->operatorState() == hal::LinkState::kLive ||
                          (station_->engagePending() && station_->operatorState() != hal::LinkState::kHolding &&
                           station_->operatorState() != hal::LinkState::kLost);
  }
  EXPECT_NE(station_->operatorState(), hal::LinkState::kLive);
  EXPECT_FALSE(robot_->moving());
  EXPECT_EQ(disagreements, 0);
  EXPECT_LE(moving_ticks, 22) << "the robot followed a station that did not hear it past T1";
  EXPECT_EQ(station_->operatorState(), hal::LinkState::kLost);
  const Vec3 held = robot_->tipReference().pose.p;
  VecN q = kQ0;
  q(0) += 0.1;  // the operator turns the leader's base joint: 5 cm and more at the tip
  setArm(leader_, q);
  run(300);
  EXPECT_LE((robot_->tipReference().pose.p - held).norm(), 1e-3) << "the tip reference moved";
}

// Motion interrupted within an epoch does not resume in it (issue 22, §3): the operator's offset
// went on meanwhile, and resuming would step the reference by it. Only a re-engage (a new epoch)
// moves again, and it anchors at the tip: the reference continuous to 1 mm.
TEST_F(TeleopPairTest, AnInterruptedEpochResumesOnlyWithAReEngageAndWithoutAStep) {
  make(OperatorInterface::kArm);
  keys_.state.stamp = clock_.now();
  pressKey(hal::kKeyManipulation);
  run(200);
  ASSERT_TRUE(robot_->moving());
  // 30 ms of statuses lost: the station holds (past T1) and so does the robot, one tick later.
  link_->statuses().dropNext(30);
  run(40);
  EXPECT_FALSE(robot_->moving());
  const Vec3 held = robot_->tipReference().pose.p;
  VecN q = kQ0;
  q(0) += 0.05;  // the operator moves meanwhile
  setArm(leader_, q);
  run(300);
  EXPECT_FALSE(robot_->moving()) << "the interrupted epoch resumed";
  EXPECT_LE((robot_->tipReference().pose.p - held).norm(), 1e-9);
  const std::uint32_t epoch = station_->epoch();
  double largest_step = 0.0;
  Vec3 previous = robot_->tipReference().pose.p;
  keys_.state.held = std::uint8_t(1u << hal::kKeyEngage);
  keys_.state.stamp = clock_.now();
  for (int k = 0; k < 200; ++k) {
    tick();
    largest_step = std::max(largest_step, (robot_->tipReference().pose.p - previous).norm());
    previous = robot_->tipReference().pose.p;
  }
  EXPECT_TRUE(robot_->moving());
  EXPECT_EQ(robot_->anchoredEpoch(), epoch + 1);
  EXPECT_LE(largest_step, 1e-3) << "the re-engage stepped the tip reference";
}

TEST_F(TeleopPairTest, TicksOfBothSidesAllocateNothing) {
  for (OperatorInterface interface : {OperatorInterface::kMouse, OperatorInterface::kArm}) {
    keys_.state.stamp = mouse_.state.stamp = clock_.now();
    make(interface);
    mouse_.state.axes[0] = 200.0;
    run(100);
    test::AllocationGuard guard;
    for (int k = 0; k < 3000; ++k) tick();
    link_->commands().dropNext(300);  // holding, lost, awaiting: the supervisor's paths too
    run(600);
    EXPECT_EQ(guard.count(), 0u);
  }
}

}  // namespace
}  // namespace teleloco::exec
