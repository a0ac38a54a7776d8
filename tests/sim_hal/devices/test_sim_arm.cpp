// The simulated arm's own holding (ArmHold) and the in-process SimArm's release: what a real arm
// does out of torque control, which the robot relies on when it releases the follower.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "hal/clock.h"
#include "sim_hal/devices/arm_plant.h"
#include "sim_hal/devices/sim_arm.h"
#include "sim_hal/devices/world_arm_plant.h"
#include "tests/support/panda.h"

namespace teleloco::sim {
namespace {

/// A plant whose state the test sets; its holding torque says which pose it was asked to hold.
class ScriptedPlant final : public ArmPlant {
 public:
  void sample(hal::JointArray& q_out, hal::JointArray& dq_out, hal::JointArray& tau) override {
    q_out = q;
    dq_out = dq;
    tau = applied;
  }
  void apply(const hal::JointArray& tau) override { applied = tau; }
  void holdingTorque(const hal::JointArray&, const hal::JointArray&, const hal::JointArray& q_hold,
                     hal::JointArray& tau) override {
    tau = q_hold;
  }
  hal::JointArray q{}, dq{}, applied{};
};

TEST(ArmHold, HoldsThePoseWhereItBeganUntilReleased) {
  ScriptedPlant plant;
  plant.q = {0.1, 0.2, 0.3, -2.0, 0.0, 1.5, 0.7};
  const hal::JointArray start = plant.q;
  ArmHold hold;
  hal::JointArray tau{};
  hold.torque(plant, tau);
  EXPECT_EQ(tau, start);
  plant.q[1] += 0.01;  // pushed away: still held towards where it began
  hold.torque(plant, tau);
  EXPECT_EQ(tau, start);
  hold.release();  // commanded, then held anew: where it is now
  hold.torque(plant, tau);
  EXPECT_EQ(tau, plant.q);
}

class FixedClock final : public hal::Clock {
 public:
  hal::Nanoseconds now() const override { return now_; }
  void sleepUntil(hal::Nanoseconds t) override { now_ = t; }
  hal::Nanoseconds now_ = 0;
};

TEST(SimArm, AReleasedArmHoldsItselfUntilActivatedAgain) {
  const Model& model = test::pandaModel();
  WorldSettings settings;
  settings.with_leader = false;
  settings.arm_mount.p = Vec3(0.15, 0.0, 0.40);  // on the base's top, as the arm protocol's test rig
  settings.follower_q0 << 0.0, 0.2, 0.0, -2.2, 0.0, 2.4, 0.785;
  World world(model, settings);
  WorldArmPlant plant(world, model, ArmSide::kFollower);
  FixedClock clock;
  SimArm arm(plant, ArmSide::kFollower, clock);
  ASSERT_EQ(arm.configure(), hal::Status::kOk);
  ASSERT_EQ(arm.activate(), hal::Status::kOk);

  hal::ArmState state;
  ASSERT_EQ(arm.read(state), hal::Status::kOk);
  EXPECT_EQ(state.faults, hal::kFaultNone);
  const hal::JointArray q0 = state.q;
  hal::ArmCommand release;
  release.release = true;  // and a torque of zero, which alone would let it fall
  double moved = 0.0;
  for (int ms = 0; ms < 2000; ++ms) {  // 2 s, commanded (released) every millisecond
    ASSERT_EQ(arm.write(release), hal::Status::kOk);
    world.step();
    world.step();
    clock.now_ += hal::kMillisecond;
    ASSERT_EQ(arm.read(state), hal::Status::kOk);
    for (int i = 0; i < hal::kArmJoints; ++i) moved = std::max(moved, std::abs(state.q[std::size_t(i)] - q0[std::size_t(i)]));
  }
  EXPECT_TRUE(arm.released());
  EXPECT_EQ(state.faults, hal::kFaultDriveError) << "out of torque control";
  EXPECT_LT(moved, 1e-3) << "held where it was released [rad]";

  hal::ArmCommand ordinary;  // a command without the flag does not take it back
  ASSERT_EQ(arm.write(ordinary), hal::Status::kOk);
  EXPECT_TRUE(arm.released());
  ASSERT_EQ(arm.deactivate(), hal::Status::kOk);
  ASSERT_EQ(arm.activate(), hal::Status::kOk);
  ASSERT_EQ(arm.read(state), hal::Status::kOk);
  EXPECT_FALSE(arm.released());
  EXPECT_EQ(state.faults, hal::kFaultNone);
}

}  // namespace
}  // namespace teleloco::sim
