// 4. The base's drive model: lag, acceleration and speed limits, and the base following it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <memory>

#include "sim_hal/world/mecanum_floor.h"
#include "sim_hal/world/wheel_drive.h"
#include "tests/sim_hal/world/world_test_support.h"

namespace teleloco::sim {
namespace {

/// Holds the follower arm at q0 (g(q) plus a stiff PD) so its swinging barely disturbs the base.
void holdArm(World& world, const Model& model, Data& data, const VecN& q0) {
  const VecN g = test::gravityTorque(model, data, world.followerQ(), world.truth().arm_root.R);
  world.setFollowerTorque(g + 100.0 * (q0 - world.followerQ()) - 5.0 * world.followerQd());
}

int stepsFor(double seconds, double step) { return static_cast<int>(std::lround(seconds / step)); }

// The world moves the base by its own rolling constraints (mecanum_floor.h); the controller
// commands and odometers by its own map (control/base/mecanum.h). Two derivations of one robot:
// any sign or lever-arm error in either breaks this.
TEST(WorldDrive, TheFloorsRollingConstraintsAgreeWithTheControllersMecanumMap) {
  const MecanumGeometry g = test::defaultSettings().geometry;
  const MecanumFloor floor(g);
  std::srand(7);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec3 twist = Vec3::Random();
    EXPECT_TRUE(floor.bodyTwist(wheelSpeedsFromTwist(g, twist)).isApprox(twist, 1e-12)) << trial;
    // Speeds that slip (not of the form M·twist): both take the least-squares twist.
    const WheelSpeeds wheels = 10.0 * WheelSpeeds::Random();
    EXPECT_TRUE(floor.bodyTwist(wheels).isApprox(twistFromWheelSpeeds(g, wheels), 1e-12)) << trial;
  }
}

// The physical directions, independent of both maps: all wheels forward drive the base forward;
// left wheels backward and right wheels forward turn it counter-clockwise (ω_z > 0) at
// r·w / (half_length + half_width); front-left and rear-right backward, the others forward,
// move it left (+y) at r·w.
TEST(WorldDrive, TheFloorMovesTheBaseTheWayTheWheelsPushIt) {
  const MecanumGeometry g = test::defaultSettings().geometry;
  const MecanumFloor floor(g);
  const double r = g.wheel_radius;
  const double k = g.half_length + g.half_width;
  EXPECT_TRUE(floor.bodyTwist(WheelSpeeds::Constant(2.0)).isApprox(Vec3(2.0 * r, 0.0, 0.0), 1e-12));
  EXPECT_TRUE(floor.bodyTwist(WheelSpeeds(-2.0, 2.0, -2.0, 2.0)).isApprox(Vec3(0.0, 0.0, 2.0 * r / k), 1e-12));
  EXPECT_TRUE(floor.bodyTwist(WheelSpeeds(-2.0, 2.0, 2.0, -2.0)).isApprox(Vec3(0.0, 2.0 * r, 0.0), 1e-12));
}

TEST(WorldDrive, WheelSpeedFollowsAStepWithTheLag) {
  WorldSettings s = test::defaultSettings();
  // 1.5 rad/s from rest needs 30 rad/s² at first: below the 40 rad/s² limit, a pure lag.
  WheelDrive drive(s.drive, s.step);
  drive.setCommand(WheelSpeeds::Constant(1.5));
  for (int k = 0; k < stepsFor(s.drive.time_constant, s.step); ++k) drive.update();
  EXPECT_NEAR(drive.speeds()(0) / 1.5, 1.0 - std::exp(-1.0), 1e-9);
  for (int k = 0; k < stepsFor(1.0, s.step); ++k) drive.update();
  EXPECT_NEAR(drive.speeds()(3), 1.5, 1e-6);
}

TEST(WorldDrive, AccelerationAndSpeedLimitsClamp) {
  WorldSettings s = test::defaultSettings();
  WheelDrive drive(s.drive, s.step);
  WheelSpeeds command;
  command << 50.0, -50.0, 10.0, -5.0;
  drive.setCommand(command);
  EXPECT_EQ(drive.command()(0), s.drive.wheel_speed_max);
  WheelSpeeds previous = drive.speeds();
  for (int k = 0; k < stepsFor(2.0, s.step); ++k) {
    drive.update();
    const double change = (drive.speeds() - previous).cwiseAbs().maxCoeff();
    EXPECT_LE(change, s.drive.wheel_accel_max * s.step * (1.0 + 1e-12));
    previous = drive.speeds();
  }
  EXPECT_NEAR(drive.speeds()(0), s.drive.wheel_speed_max, 1e-9);
  EXPECT_NEAR(drive.speeds()(1), -s.drive.wheel_speed_max, 1e-9);
  EXPECT_NEAR(drive.speeds()(2), 10.0, 1e-6);
  // Rate limited from rest: 20 rad/s at 40 rad/s² takes at least 0.5 s.
  WheelDrive fresh(s.drive, s.step);
  fresh.setCommand(command);
  for (int k = 0; k < stepsFor(0.25, s.step); ++k) fresh.update();
  EXPECT_LE(fresh.speeds()(0), 0.25 * s.drive.wheel_accel_max + 1e-9);
}

TEST(WorldDrive, BaseReachesTheCommandedTwistAndDistance) {
  const Model& model = teleloco::test::pandaModel();
  auto data = std::make_unique<Data>();
  for (const double yaw0 : {0.0, M_PI / 2.0}) {
    WorldSettings s = test::defaultSettings();
    s.with_leader = false;
    s.base_start = Vec3(1.0, 2.0, yaw0);
    World world(model, s);
    const Vec3 twist(0.5, 0.0, 0.0);  // forward in the base frame
    world.setWheelCommand(wheelSpeedsFromTwist(s.geometry, twist));
    double expected_distance = 0.0;   // ∫ v_x(wheels) dt, base frame
    const int steps = stepsFor(3.0, s.step);
    for (int k = 0; k < steps; ++k) {
      holdArm(world, model, *data, s.follower_q0);
      world.step();
      expected_distance += twistFromWheelSpeeds(s.geometry, world.wheelSpeeds()).x() * s.step;
    }
    const WorldTruth& t = world.truth();
    const Vec3 heading(std::cos(yaw0), std::sin(yaw0), 0.0);
    const Vec3 v(t.base_twist.x(), t.base_twist.y(), 0.0);
    EXPECT_NEAR(v.dot(heading), 0.5, 0.025) << "yaw0 " << yaw0;
    EXPECT_LT(std::abs(v.cross(heading).z()), 0.025);
    EXPECT_NEAR(t.base_pose.z(), yaw0, 1e-2);
    const Vec3 moved(t.base_pose.x() - 1.0, t.base_pose.y() - 2.0, 0.0);
    EXPECT_NEAR(moved.dot(heading), expected_distance, 0.02 * expected_distance);
    EXPECT_GT(expected_distance, 1.3);  // ~ 0.5 m/s · 3 s less the spin-up
    EXPECT_NEAR(t.time, 3.0, 1e-9);
  }
}

TEST(WorldDrive, BaseTurnsAtTheCommandedRateAndSpeedIsClamped) {
  const Model& model = teleloco::test::pandaModel();
  auto data = std::make_unique<Data>();
  WorldSettings s = test::defaultSettings();
  s.with_leader = false;
  World world(model, s);
  world.setWheelCommand(wheelSpeedsFromTwist(s.geometry, Vec3(0.0, 0.0, 1.0)));
  for (int k = 0; k < stepsFor(2.0, s.step); ++k) {
    holdArm(world, model, *data, s.follower_q0);
    world.step();
  }
  EXPECT_NEAR(world.truth().base_twist.z(), 1.0, 0.05);
  // A command beyond the speed limit: the wheels stop at wheel_speed_max.
  world.setWheelCommand(WheelSpeeds::Constant(100.0));
  for (int k = 0; k < stepsFor(2.0, s.step); ++k) {
    holdArm(world, model, *data, s.follower_q0);
    world.step();
  }
  EXPECT_NEAR(world.wheelSpeeds().maxCoeff(), s.drive.wheel_speed_max, 1e-9);
  const double v_max = s.drive.wheel_speed_max * s.geometry.wheel_radius;
  EXPECT_NEAR(world.truth().base_twist.head<2>().norm(), v_max, 0.05 * v_max);
}

}  // namespace
}  // namespace teleloco::sim
