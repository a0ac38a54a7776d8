// The teleoperation system's tick over fake devices: start-up anchoring, the mouse pipeline
// end to end, the supervisor's safe state on stale or lost inputs, and no allocation.
#include <gtest/gtest.h>

#include "control/model/dynamics.h"
#include "control/model/kinematics.h"
#include "firmware/executive/executive.h"
#include "firmware/teleop/teleop_system.h"
#include "hal/linux/realtime_clock.h"
#include "sim_hal/devices/loopback_link.h"
#include "tests/firmware/fake_devices.h"
#include "tests/support/alloc_guard.h"
#include "tests/support/panda.h"

namespace teleloco::exec {
namespace {

const VecN kQ0 = (VecN() << 0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785).finished();

class TeleopSystemTest : public ::testing::Test {
 protected:
  TeleopSystemTest() : model_(test::pandaModel()), follower_(clock_), base_(clock_), leader_(clock_) {
    for (int i = 0; i < 7; ++i) {
      follower_.state.q[std::size_t(i)] = kQ0(i);
      leader_.state.q[std::size_t(i)] = kQ0(i);
    }
    // The measured torque is gravity's, so the first command starts where the arm is.
    Data data;
    forwardKinematics(model_, data, kQ0);
    computeGravity(model_, data);
    for (int i = 0; i < 7; ++i) follower_.state.tau_measured[std::size_t(i)] = data.g(i);
    gravity_ = data.g;
  }

  std::unique_ptr<TeleopSystem> make(OperatorInterface interface) {
    TeleopSettings settings;
    settings.interface = interface;
    Data data;
    forwardKinematics(model_, data, kQ0);
    settings.pivot.pose = data.oMtip;
    TeleopDevices devices{follower_, base_, link_, &mouse_, &keys_, &leader_};
    auto system = std::make_unique<TeleopSystem>(model_, settings, devices, *ring_);
    system->start();
    return system;
  }

  void tick(Executive<TeleopSystem, TeleopSystem::kTasks>& executive) {
    executive.tick();
    clock_.now_ += hal::kMillisecond;
    TelemetryRecord r;
    while (ring_->pop(r)) last_record_ = r;
  }

  Model model_;
  test::FakeClock clock_;
  test::FakeArm follower_;
  test::FakeBase base_;
  test::FakeArm leader_;
  test::FakeMouse mouse_;
  test::FakeKeyboard keys_;
  sim::LoopbackLink link_{1};
  std::unique_ptr<TelemetryRing> ring_ = std::make_unique<TelemetryRing>();
  TelemetryRecord last_record_{};
  VecN gravity_;
};

using Exec = Executive<TeleopSystem, TeleopSystem::kTasks>;

TEST_F(TeleopSystemTest, StartsAnchoredTheFirstTorqueIsGravity) {
  auto system = make(OperatorInterface::kMouse);
  Exec executive(clock_, *system, TeleopSystem::frameTable(), hal::kMillisecond, &hal::monotonicNow);
  tick(executive);
  EXPECT_EQ(system->faults(), 0u);
  const VecN tau = Eigen::Map<const VecN>(follower_.command.tau.data());
  // No torque step at start: the command starts from the measured torque (gravity's here) and
  // moves at most the torque-rate limit times one tick (1000 N·m/s · 1 ms).
  EXPECT_LE((tau - gravity_).cwiseAbs().maxCoeff(), 1.0 + 1e-9);
  for (int k = 0; k < 49; ++k) tick(executive);
  EXPECT_EQ(follower_.writes, 50);
  EXPECT_EQ(system->faults(), 0u);
}

TEST_F(TeleopSystemTest, TheBaseExchangesInItsOwnSlowerFrame) {
  auto system = make(OperatorInterface::kMouse);
  Exec executive(clock_, *system, TeleopSystem::frameTable(5), hal::kMillisecond, &hal::monotonicNow);
  mouse_.state.axes[0] = 350.0;
  const int reads = base_.reads, writes = base_.writes;  // start() read it once
  for (int k = 0; k < 1000; ++k) tick(executive);
  EXPECT_EQ(base_.reads - reads, 200) << "every 5th tick of 1000";
  EXPECT_EQ(base_.writes - writes, 200);
  EXPECT_EQ(system->faults(), 0u);
  for (double w : base_.command.wheel_velocity) EXPECT_GT(w, 1.0) << "the control ran on";
}

TEST_F(TeleopSystemTest, MouseDrivesTheBaseInLocomotionAndTheButtonSwitchesMode) {
  auto system = make(OperatorInterface::kMouse);
  Exec executive(clock_, *system, TeleopSystem::frameTable(), hal::kMillisecond, &hal::monotonicNow);
  mouse_.state.axes[0] = 350.0;  // full forward
  for (int k = 0; k < 1000; ++k) tick(executive);
  EXPECT_EQ(system->controlMode(), ControlMode::kLocomotion);
  // Forward: all four wheels turn forward at the limiter's speed.
  for (double w : base_.command.wheel_velocity) EXPECT_GT(w, 1.0);
  EXPECT_GT(system->odometry().x(), 0.1);

  mouse_.state.axes[0] = 0.0;
  mouse_.state.buttons[0] = true;  // press ...
  for (int k = 0; k < 100; ++k) tick(executive);
  mouse_.state.buttons[0] = false;  // ... and release
  for (int k = 0; k < 100; ++k) tick(executive);
  EXPECT_EQ(system->controlMode(), ControlMode::kManipulation);
  EXPECT_EQ(last_record_.control_mode, 1);

  // In manipulation the base ramps to zero and a deflection moves the tip reference.
  for (int k = 0; k < 2000; ++k) tick(executive);
  for (double w : base_.command.wheel_velocity) EXPECT_NEAR(w, 0.0, 1e-12);
  const double before = last_record_.reference[2];
  mouse_.state.axes[2] = 350.0;  // along the tip's own z axis
  for (int k = 0; k < 500; ++k) tick(executive);
  EXPECT_GT(std::abs(last_record_.reference[2] - before), 0.01);
  EXPECT_EQ(system->faults(), 0u);
}

TEST_F(TeleopSystemTest, AStaleFollowerStateHoldsThePoseAndStopsTheBase) {
  auto system = make(OperatorInterface::kMouse);
  Exec executive(clock_, *system, TeleopSystem::frameTable(), hal::kMillisecond, &hal::monotonicNow);
  mouse_.state.axes[1] = 350.0;  // drive sideways
  for (int k = 0; k < 1000; ++k) tick(executive);
  ASSERT_GT(std::abs(base_.command.wheel_velocity[0]), 1.0);
  follower_.frozen = true;  // the driver stops delivering
  follower_.frozen_stamp = clock_.now();
  tick(executive);
  EXPECT_NE(system->faults() & kFaultFollowerState, 0u);
  double previous = std::abs(base_.command.wheel_velocity[0]);
  for (int k = 0; k < 2000; ++k) {
    tick(executive);
    const double now = std::abs(base_.command.wheel_velocity[0]);
    EXPECT_LE(now, previous + 1e-12);  // ramps down, never up
    previous = now;
  }
  EXPECT_NEAR(previous, 0.0, 1e-12);
  EXPECT_EQ(last_record_.holding, 1);
  for (double v : last_record_.qd_star) EXPECT_EQ(v, 0.0);
}

TEST_F(TeleopSystemTest, ALostLinkIsAFault) {
  auto system = make(OperatorInterface::kArm);
  Exec executive(clock_, *system, TeleopSystem::frameTable(), hal::kMillisecond, &hal::monotonicNow);
  for (int k = 0; k < 100; ++k) tick(executive);
  EXPECT_EQ(system->faults(), 0u);
  link_.onError();  // the transport is gone: send and receive fail
  for (int k = 0; k < 100; ++k) tick(executive);
  EXPECT_NE(system->faults() & kFaultLink, 0u);
}

TEST_F(TeleopSystemTest, StartUpFailsLoudlyWhenADeviceDoesNotActivate) {
  follower_.fail_activate = true;
  TeleopSettings settings;
  settings.interface = OperatorInterface::kMouse;
  TeleopDevices devices{follower_, base_, link_, &mouse_, nullptr, nullptr};
  TeleopSystem system(model_, settings, devices, *ring_);
  EXPECT_THROW(system.start(), std::runtime_error);
}

TEST_F(TeleopSystemTest, TheArmInterfaceNeedsItsDevices) {
  TeleopSettings settings;
  settings.interface = OperatorInterface::kArm;
  TeleopDevices devices{follower_, base_, link_, &mouse_, nullptr, nullptr};
  EXPECT_THROW(TeleopSystem(model_, settings, devices, *ring_), std::invalid_argument);
}

TEST_F(TeleopSystemTest, TicksAllocateNothing) {
  for (OperatorInterface interface : {OperatorInterface::kMouse, OperatorInterface::kArm}) {
    auto system = make(interface);
    Exec executive(clock_, *system, TeleopSystem::frameTable(), hal::kMillisecond, &hal::monotonicNow);
    mouse_.state.axes[0] = 200.0;
    for (int k = 0; k < 100; ++k) tick(executive);
    test::AllocationGuard guard;
    for (int k = 0; k < 5000; ++k) tick(executive);
    EXPECT_EQ(guard.count(), 0u);
    system->stop();
  }
}

}  // namespace
}  // namespace teleloco::exec
