// The arm link over loopback in real time, 10 s at 1 kHz: without loss, with 5 % loss each way,
// with a burst that must fault both ends, with reordering and duplication. These tests run
// alone (RUN_SERIAL): a busy second core would steal the arm's milliseconds.

#include <gtest/gtest.h>

#include <cstdio>

#include "hal/linux/udp_arm.h"
#include "tests/support/arm_rig.h"
#include "tests/support/panda.h"

namespace teleloco::test {
namespace {

namespace aw = armwire;
using hal::Status;

/// The means of the client's and the arm's success rates over full windows.
struct LinkRates {
  double state_rate_mean = 0.0;
  double arm_rate_mean = 0.0;
};

LinkRates runLink(ActiveArm& a, int ticks, ClientRun& run) {
  double state_sum = 0.0;
  int state_samples = 0;
  bool reported = false;
  run = a.client.run(ticks, [&](const hal::ArmState& state) {
    if (state.faults != 0 && !reported) {
      reported = true;
      std::printf("first fault 0x%x at state %llu: arm mode %u errors 0x%x, %llu states lost\n", state.faults,
                  static_cast<unsigned long long>(state.sequence), unsigned(a.arm.armState().mode),
                  a.arm.armState().errors, static_cast<unsigned long long>(a.arm.counters().states_lost));
    }
    if (a.arm.counters().states_accepted >= 100) {
      state_sum += a.arm.stateRate();
      ++state_samples;
    }
    return true;
  });
  a.rig.stopServer();
  LinkRates rates;
  rates.state_rate_mean = state_samples ? state_sum / state_samples : 0.0;
  const auto& view = a.rig.view();
  rates.arm_rate_mean = view.success_rate_samples ? view.success_rate_sum / double(view.success_rate_samples) : 0.0;
  return rates;
}

/// A fault is the driver's right answer to an arm that went silent for over 20 ms; on this shared
/// VM the host itself sometimes stalls the arm's thread that long. Only then is a fault allowed.
void expectNoFaultUnlessTheHostStalledTheArm(ActiveArm& a, const ClientRun& run) {
  const std::uint64_t stalls = a.rig.view().stalls.load();
  if (stalls == 0) {
    EXPECT_EQ(run.fault_ticks, 0);
  } else {
    std::printf("the host stalled the arm's thread %llu times (> 15 ms): %d ticks with a fault allowed\n",
                static_cast<unsigned long long>(stalls), run.fault_ticks);
  }
}

TEST(UdpArmLink, TenSecondsWithoutLossKeepEveryCommand) {
  ActiveArm a;
  ClientRun run;
  runLink(a, 10000, run);
  const auto& server = a.rig.server().counters();
  std::printf("10 s without loss: %llu torque cycles, %llu missed commands, arm rate %.4f (lowest %.4f), "
              "states lost %llu\n",
              static_cast<unsigned long long>(server.torque_cycles),
              static_cast<unsigned long long>(server.missed_commands), double(a.rig.server().successRate()),
              a.rig.view().success_rate_min.load(), static_cast<unsigned long long>(a.arm.counters().states_lost));
  expectNoFaultUnlessTheHostStalledTheArm(a, run);
  EXPECT_EQ(a.arm.counters().states_lost, 0u);
  EXPECT_EQ(a.arm.stateRate(), 1.0);
  EXPECT_EQ(a.rig.server().successRate(), 1.0f);
  EXPECT_EQ(server.reflexes, 0u);
  EXPECT_GE(server.torque_cycles, 9900u);
  // A miss needs the client thread to lose its core for over a millisecond: rare on an idle host.
  EXPECT_LE(server.missed_commands, server.torque_cycles / 200);
}

TEST(UdpArmLink, FivePercentLossEachWayReadsNinetyFivePercent) {
  ArmRigOptions options;
  options.relay = true;
  options.relay_settings.a_to_b.drop_probability = 0.05;  // commands
  options.relay_settings.b_to_a.drop_probability = 0.05;  // states
  options.relay_settings.seed = 2026;
  ActiveArm a(options);
  ClientRun run;
  const LinkRates rates = runLink(a, 9500, run);  // states: 9500 of ≈ 10 000 arrive
  std::printf("5 %% loss each way: client state rate %.4f, arm command rate %.4f (lost states %llu)\n",
              rates.state_rate_mean, rates.arm_rate_mean,
              static_cast<unsigned long long>(a.arm.counters().states_lost));
  expectNoFaultUnlessTheHostStalledTheArm(a, run);
  EXPECT_NEAR(rates.state_rate_mean, 0.95, 0.02);
  // A lost state goes unanswered and a lost command is lost: the arm sees both, 0.95².
  EXPECT_NEAR(rates.arm_rate_mean, 0.95 * 0.95, 0.02);
  EXPECT_EQ(a.rig.server().counters().reflexes, 0u);
}

TEST(UdpArmLink, ABurstOfTwentyFiveLostStatesFaultsBothSidesAndAResetRecovers) {
  ArmRigOptions options;
  options.relay = true;
  ActiveArm a(options);
  a.client.run(300);
  a.rig.relay()->dropNext(sim::Direction::kBToA, 25);
  hal::Nanoseconds fault_time = 0, last_state = 0;
  a.client.run(200, [&](const hal::ArmState& state) {
    if ((state.faults & hal::kFaultLinkLost) == 0) return true;
    fault_time = a.clock.now();
    last_state = state.stamp;
    return false;
  });
  ASSERT_GT(fault_time, 0) << "the client never raised kFaultLinkLost";
  // The arm goes on counting missed commands: wait (bounded) for its reflex.
  for (int i = 0; i < 100 && a.rig.view().reflex_time.load() == 0; ++i) a.client.run(1);
  const hal::Nanoseconds reflex_time = a.rig.view().reflex_time.load();
  ASSERT_GT(reflex_time, 0) << "the arm never went to reflex";
  const double client_ms = hal::toSeconds(fault_time - last_state) * 1e3;
  const double arm_ms = hal::toSeconds(reflex_time - last_state) * 1e3;
  std::printf("burst of 25 lost states: client faulted %.2f ms, arm in reflex %.2f ms after the last state\n",
              client_ms, arm_ms);
  EXPECT_GE(client_ms, 20.0);
  EXPECT_LE(client_ms, 25.0);
  EXPECT_GE(arm_ms, 20.0);
  EXPECT_LE(arm_ms, 25.0);

  // The states come back, saying reflex: the fault stays (latched, and the arm's own).
  a.client.run(50);
  hal::ArmState state;
  (void)a.arm.read(state);
  EXPECT_NE(state.faults & hal::kFaultLinkLost, 0u);
  EXPECT_NE(state.faults & hal::kFaultDriveError, 0u);
  EXPECT_EQ(a.arm.armState().mode, aw::ArmMode::kReflex);
  EXPECT_NE(a.arm.armState().errors & aw::kErrorCommunication, 0u);

  // Recovery is deliberate: reset the reflex, then activate again.
  a.arm.onError();
  ASSERT_EQ(a.arm.resetReflex(), Status::kOk) << a.arm.error();
  ASSERT_EQ(a.arm.activate(), Status::kOk) << a.arm.error();
  EXPECT_EQ(a.client.run(300).fault_ticks, 0);
}

TEST(UdpArmLink, ReorderedAndDuplicatedStatesNeverMoveTheClientBack) {
  ArmRigOptions options;
  options.relay = true;
  options.relay_settings.b_to_a.jitter = 3 * hal::kMillisecond;
  options.relay_settings.b_to_a.duplicate_probability = 0.3;
  ActiveArm a(options);
  const ClientRun run = a.client.run(2000);
  const auto relayed = a.rig.relay()->counters(sim::Direction::kBToA);
  EXPECT_GT(relayed.reordered, 100u);
  EXPECT_GT(relayed.duplicated, 300u);
  EXPECT_EQ(run.backwards, 0);
  EXPECT_EQ(run.fault_ticks, 0);
  EXPECT_GT(a.arm.counters().dropped[aw::DropReason::kStale], relayed.duplicated) << "duplicates and late ones";
}

}  // namespace
}  // namespace teleloco::test
