// The arm link over loopback in real time, 10 s at 1 kHz: without loss, with 5 % loss each way,
// with a burst that must fault both ends, with reordering and duplication. These tests run
// alone (RUN_SERIAL): a busy second core would steal the arm's milliseconds.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "hal/linux/udp_arm.h"
#include "tests/support/arm_rig.h"
#include "tests/support/panda.h"

namespace teleloco::test {
namespace {

namespace aw = armwire;
using hal::Status;

/// What one real-time run of the link measured.
struct LinkRun {
  ClientRun client;
  // Both rates are sampled at the client's ticks, once their 100-cycle windows are full: after
  // the client's last tick the arm goes on for a cycle or two that nobody answers, by design.
  double state_rate_mean = 0.0;  ///< the client's success rate, mean over full windows
  double arm_rate_mean = 0.0;    ///< the arm's, likewise
  double state_rate = 0.0;       ///< the client's at its last tick
  double arm_rate = 0.0;         ///< the arm's at the client's last tick
  double arm_rate_min = 1.0;     ///< the arm's lowest over the client's ticks
  sim::ArmServerCounters server;
  std::uint64_t states_lost = 0;
  std::uint64_t stale_dropped = 0;
  sim::RelayCounters relayed_states;
  /// Times the host stalled one of the link's three threads (arm, relay, client) for over 15 ms.
  /// The driver rightly faults on an arm that goes silent for 20 ms, so such a run measures this
  /// shared VM, not the link.
  std::uint64_t host_stalls = 0;
};

LinkRun runLinkOnce(const ArmRigOptions& options, int ticks) {
  ActiveArm a(options);
  LinkRun r;
  double state_sum = 0.0, arm_sum = 0.0;
  int state_samples = 0, arm_samples = 0;
  bool reported = false;
  const auto& view = a.rig.view();
  r.client = a.client.run(ticks, [&](const hal::ArmState& state) {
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
    if (view.torque_cycles.load() >= 100) {
      r.arm_rate = view.success_rate.load();
      r.arm_rate_min = std::min(r.arm_rate_min, r.arm_rate);
      arm_sum += r.arm_rate;
      ++arm_samples;
    }
    return true;
  });
  r.state_rate = a.arm.stateRate();
  a.rig.stopServer();
  r.state_rate_mean = state_samples ? state_sum / state_samples : 0.0;
  r.arm_rate_mean = arm_samples ? arm_sum / arm_samples : 0.0;
  r.server = a.rig.server().counters();
  r.states_lost = a.arm.counters().states_lost;
  r.stale_dropped = a.arm.counters().dropped[aw::DropReason::kStale];
  if (a.rig.relay() != nullptr) r.relayed_states = a.rig.relay()->counters(sim::Direction::kBToA);
  r.host_stalls = view.stalls.load() + std::uint64_t(r.client.stalls) +
                  (a.rig.relay() != nullptr ? a.rig.relay()->stalls() : 0u);
  return r;
}

/// Runs the link until the host leaves one run unstalled, at most three times: a stalled run's
/// figures are discarded (and said), an unstalled one is held to every expectation. Three stalled
/// runs in a row skip the test, saying why: the VM gave nothing to measure.
LinkRun runLink(const ArmRigOptions& options, int ticks) {
  constexpr int kAttempts = 3;
  LinkRun r;
  for (int attempt = 1; attempt <= kAttempts; ++attempt) {
    r = runLinkOnce(options, ticks);
    if (r.host_stalls == 0) return r;
    std::printf("attempt %d: the host stalled the link's threads %llu times (> 15 ms, %d ticks with a fault); "
                "its figures are discarded\n",
                attempt, static_cast<unsigned long long>(r.host_stalls), r.client.fault_ticks);
  }
  return r;
}

#define SKIP_IF_THE_HOST_STALLED(run) \
  if ((run).host_stalls != 0) GTEST_SKIP() << "the host stalled every attempt: nothing measured"

TEST(UdpArmLink, TenSecondsWithoutLossKeepEveryCommand) {
  const LinkRun r = runLink({}, 10000);
  SKIP_IF_THE_HOST_STALLED(r);
  std::printf("10 s without loss: %llu torque cycles, %llu missed commands, arm rate %.4f (lowest %.4f), "
              "states lost %llu\n",
              static_cast<unsigned long long>(r.server.torque_cycles),
              static_cast<unsigned long long>(r.server.missed_commands), r.arm_rate, r.arm_rate_min,
              static_cast<unsigned long long>(r.states_lost));
  EXPECT_EQ(r.client.fault_ticks, 0);
  EXPECT_EQ(r.states_lost, 0u);
  EXPECT_EQ(r.state_rate, 1.0);
  EXPECT_EQ(r.arm_rate, 1.0);
  EXPECT_EQ(r.server.reflexes, 0u);
  EXPECT_GE(r.server.torque_cycles, 9900u);
  // A miss needs the client thread to lose its core for over a millisecond: rare on an idle host.
  EXPECT_LE(r.server.missed_commands, r.server.torque_cycles / 200);
}

TEST(UdpArmLink, FivePercentLossEachWayReadsNinetyFivePercent) {
  ArmRigOptions options;
  options.relay = true;
  options.relay_settings.a_to_b.drop_probability = 0.05;  // commands
  options.relay_settings.b_to_a.drop_probability = 0.05;  // states
  options.relay_settings.seed = 2026;
  const LinkRun r = runLink(options, 9500);  // states: 9500 of ≈ 10 000 arrive
  SKIP_IF_THE_HOST_STALLED(r);
  std::printf("5 %% loss each way: client state rate %.4f, arm command rate %.4f (lost states %llu)\n",
              r.state_rate_mean, r.arm_rate_mean, static_cast<unsigned long long>(r.states_lost));
  EXPECT_EQ(r.client.fault_ticks, 0);
  EXPECT_NEAR(r.state_rate_mean, 0.95, 0.02);
  // A lost state goes unanswered and a lost command is lost: the arm sees both, 0.95².
  EXPECT_NEAR(r.arm_rate_mean, 0.95 * 0.95, 0.02);
  EXPECT_EQ(r.server.reflexes, 0u);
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

  // Recovery is deliberate (the robot's, at the operator's engage): recover() resets the reflex
  // over the protocol and starts torque control again.
  a.arm.onError();
  ASSERT_EQ(a.arm.recover(), Status::kOk) << a.arm.error();
  EXPECT_EQ(a.arm.armState().mode, aw::ArmMode::kTorque);
  EXPECT_EQ(a.client.run(300).fault_ticks, 0);
}

TEST(UdpArmLink, ReorderedAndDuplicatedStatesNeverMoveTheClientBack) {
  ArmRigOptions options;
  options.relay = true;
  options.relay_settings.b_to_a.jitter = 3 * hal::kMillisecond;
  options.relay_settings.b_to_a.duplicate_probability = 0.3;
  const LinkRun r = runLink(options, 2000);
  SKIP_IF_THE_HOST_STALLED(r);
  EXPECT_GT(r.relayed_states.reordered, 100u);
  EXPECT_GT(r.relayed_states.duplicated, 300u);
  EXPECT_EQ(r.client.backwards, 0);
  EXPECT_EQ(r.client.fault_ticks, 0);
  EXPECT_GT(r.stale_dropped, r.relayed_states.duplicated) << "duplicates and late ones";
}

}  // namespace
}  // namespace teleloco::test
