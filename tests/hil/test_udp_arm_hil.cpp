// The arm protocol over the guest's loopback with the kernel's netem adding delay and loss, in a
// network namespace of this test's own: the driver against the arm server through real
// impairment instead of the project's relay. Guest time is unreliable (stalls of 20–30 ms), so
// the loss limits are loose and only lower bounds on time are checked.

#include <sched.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "tests/support/arm_rig.h"

namespace teleloco::test {
namespace {

/// Runs a shell command; its exit status.
int sh(const std::string& command) { return std::system(command.c_str()); }

class UdpArmOverNetem : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // A namespace of its own (needs root): its lo carries the qdisc, nothing outside is touched.
    namespace_ok_ = ::unshare(CLONE_NEWNET) == 0 && sh("ip link set lo up") == 0 &&
                    sh("tc qdisc add dev lo root netem delay 5ms loss 2% 2>/dev/null") == 0;
  }
  void SetUp() override {
    if (namespace_ok_) return;
    if (std::getenv("HIL_GUEST") != nullptr) FAIL() << "in the HIL guest without a network namespace or netem";
    GTEST_SKIP() << "needs root, network namespaces and sch_netem (ctest -L hil in the guest)";
  }
  static bool namespace_ok_;
};
bool UdpArmOverNetem::namespace_ok_ = false;

TEST_F(UdpArmOverNetem, TheLinkRunsThroughDelayAndLossAndSeesThem) {
  ArmRigOptions options;
  options.server.lost_command_limit = 500;  // the guest stalls for tens of milliseconds
  // netem's loss also drops TCP: a lost SYN or SYN-ACK (4 % of runs at 2 %) is resent after 1 s.
  options.client_timeout = 7 * hal::kSecond;
  ActiveArm a(options);
  hal::Nanoseconds worst_one_way = 0, best_one_way = hal::kSecond;
  const ClientRun run = a.client.run(2000, [&](const hal::ArmState& state) {
    const hal::Nanoseconds one_way = state.stamp - a.arm.armState().stamp;  // one clock, one machine
    worst_one_way = std::max(worst_one_way, one_way);
    best_one_way = std::min(best_one_way, one_way);
    return true;
  });
  a.rig.stopServer();
  const auto& server = a.rig.server().counters();
  std::printf("netem 5 ms, 2 %%: %d ticks, one-way %.1f–%.1f ms, states lost %llu, arm fresh %llu of %llu\n",
              run.ticks, hal::toSeconds(best_one_way) * 1e3, hal::toSeconds(worst_one_way) * 1e3,
              static_cast<unsigned long long>(a.arm.counters().states_lost),
              static_cast<unsigned long long>(server.fresh_commands),
              static_cast<unsigned long long>(server.torque_cycles));
  EXPECT_GE(best_one_way, 5 * hal::kMillisecond) << "netem's delay is a lower bound";
  EXPECT_GT(a.arm.counters().states_lost, 0u) << "netem's loss shows as gaps in the ids";
  EXPECT_GT(server.fresh_commands, server.torque_cycles / 2);
  EXPECT_EQ(server.reflexes, 0u);
}

}  // namespace
}  // namespace teleloco::test
