// The graded loss policy of one side (docs/protocols.md §4.4), tick by tick on a fake clock.
#include <gtest/gtest.h>

#include "firmware/teleop/link_supervisor.h"

namespace teleloco::exec {
namespace {

using hal::LinkState;
constexpr hal::Nanoseconds kMs = hal::kMillisecond;

/// Ticks at 1 ms with no message until `until`, returns the state then.
LinkState silentUntil(LinkSupervisor& s, hal::Nanoseconds& now, hal::Nanoseconds until) {
  LinkState state = s.state();
  while (now < until) {
    now += kMs;
    state = s.update(now, false, true, false);
  }
  return state;
}

TEST(LinkSupervisor, StartsAwaitingEngagementAndEngagesOnlyWhenTold) {
  LinkSupervisor s(LinkTimeouts{});
  s.start(0);
  EXPECT_EQ(s.update(kMs, true, true, false), LinkState::kAwaitingEngage);
  EXPECT_EQ(s.update(2 * kMs, true, true, true), LinkState::kLive);
}

TEST(LinkSupervisor, HoldsPastT1IsLostPastT2AndWaitsForTheOperatorAfterwards) {
  LinkSupervisor s(LinkTimeouts{});
  s.start(0);
  s.update(kMs, true, true, true);
  hal::Nanoseconds now = kMs;
  EXPECT_EQ(silentUntil(s, now, 21 * kMs), LinkState::kLive) << "a gap of exactly T1 is still live";
  EXPECT_EQ(silentUntil(s, now, 22 * kMs), LinkState::kHolding);
  EXPECT_EQ(silentUntil(s, now, 201 * kMs), LinkState::kHolding);
  EXPECT_EQ(silentUntil(s, now, 202 * kMs), LinkState::kLost);
  now += kMs;
  EXPECT_EQ(s.update(now, true, true, false), LinkState::kAwaitingEngage) << "fresh again: not live yet";
  now += kMs;
  EXPECT_EQ(s.update(now, true, true, false), LinkState::kAwaitingEngage);
  now += kMs;
  EXPECT_EQ(s.update(now, true, true, true), LinkState::kLive);
}

TEST(LinkSupervisor, AHoldingGapThatEndsStillNeedsReEngaging) {
  LinkSupervisor s(LinkTimeouts{});
  s.start(0);
  s.update(kMs, true, true, true);
  hal::Nanoseconds now = kMs;
  silentUntil(s, now, 30 * kMs);
  ASSERT_EQ(s.state(), LinkState::kHolding);
  now += kMs;
  EXPECT_EQ(s.update(now, true, true, true), LinkState::kAwaitingEngage)
      << "the engagement must come after the gap, not with its first message";
}

TEST(LinkSupervisor, AnUnhealthySideIsInTheSafeStateThoughItsMessagesAreFresh) {
  LinkSupervisor s(LinkTimeouts{});
  s.start(0);
  s.update(kMs, true, true, true);
  EXPECT_EQ(s.update(2 * kMs, true, false, false), LinkState::kLost);
  EXPECT_EQ(s.update(3 * kMs, true, true, true), LinkState::kAwaitingEngage);
  EXPECT_EQ(s.update(4 * kMs, true, true, true), LinkState::kLive);
}

TEST(LinkSupervisor, TimeoutsAreValidatedWithTheirUnits) {
  EXPECT_STREQ(validate(LinkTimeouts{}), "");
  LinkTimeouts t;
  t.hold = kMs;
  EXPECT_NE(std::string(validate(t)).find("ms"), std::string::npos);
  t = LinkTimeouts{};
  t.lost = t.hold;
  EXPECT_NE(std::string(validate(t)).find("T1"), std::string::npos);
}

}  // namespace
}  // namespace teleloco::exec
