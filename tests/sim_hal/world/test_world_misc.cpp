// Determinism, start-up validation and the allocation-free step.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>

#include <ode/ode.h>

#include "tests/sim_hal/world/world_test_support.h"
#include "tests/support/alloc_guard.h"

namespace teleloco::sim {
namespace {

/// A fixed, reproducible command sequence for both arms and the base at step k.
void drive(World& world, const Model& model, int k) {
  VecN tau;
  for (int i = 0; i < kDof; ++i) tau(i) = 0.4 * model.tau_max(i) * std::sin(0.003 * k * (i + 1));
  world.setFollowerTorque(tau);
  world.setLeaderTorque(-tau);
  world.setWheelCommand(WheelSpeeds(3.0, -1.0, 2.0, 0.5) * std::cos(0.001 * k));
  Vec6 wrench;
  wrench << 5.0 * std::sin(0.01 * k), 2.0, -3.0, 0.1, 0.0, 0.2;
  world.setHandWrench(wrench);
}

// 6. Same build, same commands → bit-identical state.
TEST(WorldMisc, TwoIdenticalWorldsStayBitIdentical) {
  const Model& model = teleloco::test::pandaModel();
  const WorldSettings s = test::defaultSettings();
  World a(model, s);
  World b(model, s);
  for (int k = 0; k < 1000; ++k) {
    drive(a, model, k);
    drive(b, model, k);
    a.step();
    b.step();
  }
  EXPECT_GT((a.followerQ() - s.follower_q0).norm(), 0.01);  // something did happen
  EXPECT_TRUE(a.followerQ() == b.followerQ());
  EXPECT_TRUE(a.followerQd() == b.followerQd());
  EXPECT_TRUE(a.leaderQ() == b.leaderQ());
  EXPECT_TRUE(a.truth().base_pose == b.truth().base_pose);
  EXPECT_TRUE(a.truth().handle.p == b.truth().handle.p);
}

void expectRejected(const WorldSettings& s, const std::string& field) {
  try {
    World world(teleloco::test::pandaModel(), s);
    ADD_FAILURE() << "accepted bad " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

// 7. Bad settings fail at construction, naming the field.
TEST(WorldMisc, BadSettingsAreRejectedByName) {
  WorldSettings s = test::defaultSettings();
  s.step = 3e-4;  // 1 ms is 3.33 steps
  expectRejected(s, "step");
  s.step = 0.0;
  expectRejected(s, "step");
  s.step = 2e-3;  // larger than 1 ms
  expectRejected(s, "step");

  s = test::defaultSettings();
  s.follower_q0(3) = 0.0;  // joint 4's range is [−3.07, −0.07]
  expectRejected(s, "follower_q0[3]");
  s = test::defaultSettings();
  s.leader_q0(5) = 4.0;
  expectRejected(s, "leader_q0[5]");
  s.with_leader = false;  // the leader's settings are not used then
  EXPECT_NO_THROW(World(teleloco::test::pandaModel(), s));

  s = test::defaultSettings();
  s.drive.time_constant = 0.0;
  expectRejected(s, "drive.time_constant");
  s = test::defaultSettings();
  s.base_mass = -1.0;
  expectRejected(s, "base_mass");
  s = test::defaultSettings();
  s.base_size.y() = 0.0;
  expectRejected(s, "base_size");

  s = test::defaultSettings();
  s.step = 1e-3 / 4.0;  // and a good one is accepted
  EXPECT_NO_THROW(World(teleloco::test::pandaModel(), s));
}

// ODE's own allocations go through these, so the guard (which counts the test's malloc calls)
// sees every dAlloc of the engine as well.
void* countedAlloc(dsizeint size) { return std::malloc(size); }
void* countedRealloc(void* p, dsizeint, dsizeint size) { return std::realloc(p, size); }
void countedFree(void* p, dsizeint) { std::free(p); }

// 8. After a warm-up, stepping and every accessor allocate nothing, ODE included.
TEST(WorldMisc, StepAllocatesNothingAfterWarmUp) {
  dSetAllocHandler(countedAlloc);
  dSetReallocHandler(countedRealloc);
  dSetFreeHandler(countedFree);
  {
    const Model& model = teleloco::test::pandaModel();
    const WorldSettings s = test::defaultSettings();
    World world(model, s);
    for (int k = 0; k < 10; ++k) {
      drive(world, model, k);
      world.step();
    }
    {
      // The counter must see ODE's allocations, or the zero below would prove nothing.
      teleloco::test::AllocationGuard probe;
      dFree(dAlloc(64), 64);
      EXPECT_EQ(probe.count(), 1u);
    }
    double checksum = 0.0;
    teleloco::test::AllocationGuard guard;
    for (int k = 10; k < 2510; ++k) {
      drive(world, model, k);
      world.step();
      const WorldTruth& t = world.truth();
      checksum += t.follower_tip.p.x() + t.handle_twist(0) + world.followerQ()(0) +
                  world.followerQd()(1) + world.followerTorque()(2) + world.leaderQ()(3) +
                  world.leaderQd()(4) + world.leaderTorque()(5) + world.wheelSpeeds()(0) +
                  world.step_size();
    }
    EXPECT_EQ(guard.count(), 0u);
    EXPECT_TRUE(std::isfinite(checksum));
  }
  dSetAllocHandler(nullptr);
  dSetReallocHandler(nullptr);
  dSetFreeHandler(nullptr);
}

}  // namespace
}  // namespace teleloco::sim
