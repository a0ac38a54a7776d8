// The evdev event processing from recorded sequences, as libevdev delivers them: REL and ABS
// 3D mice, frames applied at SYN_REPORT, the held value per axis, silence zeroing a released
// axis, SYN_DROPPED with libevdev's sync events, buttons, and the mode keys.

#include "hal/linux/evdev_events.h"

#include <gtest/gtest.h>

#include <vector>

#include "tests/support/alloc_guard.h"

namespace teleloco::evdev {
namespace {

constexpr hal::Nanoseconds kMs = hal::kMillisecond;

/// A SpaceMouse report: its axes (code, value) then SYN_REPORT, all at time t [ms].
std::vector<Event> report(int t_ms, std::uint16_t type, std::initializer_list<std::pair<int, int>> axes) {
  std::vector<Event> events;
  for (auto [code, value] : axes) events.push_back({t_ms * kMs, type, std::uint16_t(code), value});
  events.push_back({t_ms * kMs, kEvSyn, kSynReport, 0});
  return events;
}

void play(MouseEvents& m, const std::vector<Event>& events) {
  for (const Event& e : events) m.process(e);
}

hal::MouseState sampleAt(const MouseEvents& m, int t_ms) {
  hal::MouseState s;
  m.sample(t_ms * kMs, s);
  return s;
}

TEST(MouseEvents, AFrameTakesEffectAtSynReportOnly) {
  MouseEvents m;
  m.process({0, kEvRel, 0, 120});
  m.process({0, kEvRel, 2, -40});
  EXPECT_EQ(sampleAt(m, 1).axes[0], 0.0) << "not before the frame ends";
  m.process({0, kEvSyn, kSynReport, 0});
  EXPECT_EQ(sampleAt(m, 1).axes[0], 120.0);
  EXPECT_EQ(sampleAt(m, 1).axes[2], -40.0);
  EXPECT_EQ(m.counters().reports, 1u);
}

TEST(MouseEvents, RelativeAxesAreHeldWhileReportedAndZeroedWhenSilent) {
  MouseEvents m;  // REL, 100 ms silence timeout
  // The device alternates translation (x, y, z) and rotation (rx, ry, rz) every 8 ms; x is held
  // at 200, rz at −90, the others at 0 (the kernel drops zero REL values: they never come).
  for (int t = 0; t <= 400; t += 16) {
    play(m, report(t, kEvRel, {{0, 200}}));
    play(m, report(t + 8, kEvRel, {{5, -90}}));
  }
  hal::MouseState s = sampleAt(m, 410);
  EXPECT_EQ(s.axes[0], 200.0);
  EXPECT_EQ(s.axes[5], -90.0);
  EXPECT_EQ(s.axes[1], 0.0);
  EXPECT_EQ(s.stamp, 408 * kMs);
  // Released: x comes back as small values, then nothing (its last non-zero value, then silence).
  play(m, report(424, kEvRel, {{0, 3}}));
  EXPECT_EQ(sampleAt(m, 430).axes[0], 3.0);
  EXPECT_EQ(sampleAt(m, 524).axes[0], 3.0) << "held up to the timeout";
  EXPECT_EQ(sampleAt(m, 525).axes[0], 0.0) << "zeroed after 100 ms without events";
  EXPECT_EQ(sampleAt(m, 525).axes[5], 0.0) << "rz, silent since 408 ms";
}

TEST(MouseEvents, AbsoluteAxesAreScaledFromTheirRangeAndZeroedOnlyWhenTheDeviceIsSilent) {
  MouseEventSettings settings;
  settings.kind = AxisKind::kAbsolute;
  settings.ranges.fill(AxisRange{0, 1000});  // centre 500, half-range 500 → ±350 counts
  MouseEvents m(settings);
  play(m, report(0, kEvAbs, {{0, 1000}, {1, 500}, {2, 250}}));
  hal::MouseState s = sampleAt(m, 1);
  EXPECT_DOUBLE_EQ(s.axes[0], 350.0);
  EXPECT_DOUBLE_EQ(s.axes[1], 0.0);
  EXPECT_DOUBLE_EQ(s.axes[2], -175.0);
  // x holds still (the kernel sends no unchanged ABS value) while z moves: x is held.
  for (int t = 8; t <= 400; t += 8) play(m, report(t, kEvAbs, {{2, 250 + t % 16}}));
  EXPECT_DOUBLE_EQ(sampleAt(m, 405).axes[0], 350.0);
  // The whole device silent past the timeout: everything reads 0.
  EXPECT_DOUBLE_EQ(sampleAt(m, 501).axes[0], 0.0);
}

TEST(MouseEvents, SynDroppedThrowsAwayTheFrameAndTheSyncEventsRestoreTheState) {
  MouseEventSettings settings;
  settings.kind = AxisKind::kAbsolute;
  settings.ranges.fill(AxisRange{-350, 350});
  MouseEvents m(settings);
  play(m, report(0, kEvAbs, {{0, 100}, {3, -20}}));
  // A frame interrupted by the kernel's buffer overrun: libevdev reports SYN_DROPPED…
  m.process({8 * kMs, kEvAbs, 0, 300});
  m.process({9 * kMs, kEvSyn, kSynDropped, 0});
  EXPECT_EQ(sampleAt(m, 9).axes[0], 100.0) << "the half frame was not applied";
  // …then the sync events: the device's state as it is now, closed by a SYN_REPORT.
  play(m, report(10, kEvAbs, {{0, 250}, {3, 0}}));
  const hal::MouseState s = sampleAt(m, 10);
  EXPECT_EQ(s.axes[0], 250.0);
  EXPECT_EQ(s.axes[3], 0.0);
  EXPECT_EQ(m.counters().dropped, 1u);
  EXPECT_EQ(m.counters().discarded, 1u);
}

TEST(MouseEvents, ButtonsFollowTheirKeyEventsAndOthersAreIgnored) {
  MouseEvents m;
  m.process({0, kEvKey, kBtn1, 1});
  m.process({0, kEvKey, 0x110 /* BTN_LEFT */, 1});
  m.process({0, 4 /* EV_MSC */, 4, 90001});
  m.process({0, kEvSyn, kSynReport, 0});
  hal::MouseState s = sampleAt(m, 1);
  EXPECT_FALSE(s.buttons[0]);
  EXPECT_TRUE(s.buttons[1]);
  EXPECT_EQ(m.counters().ignored, 2u);
  m.process({5 * kMs, kEvKey, kBtn1, 0});
  m.process({5 * kMs, kEvSyn, kSynReport, 0});
  EXPECT_FALSE(sampleAt(m, 6).buttons[1]);
}

TEST(MouseEvents, ProcessingAndSamplingAllocateNothing) {
  MouseEvents m;
  hal::MouseState s;
  test::AllocationGuard guard;
  for (int t = 0; t < 10000; ++t) {
    m.process({t * kMs, kEvRel, std::uint16_t(t % 6), t % 700 - 350});
    m.process({t * kMs, kEvSyn, kSynReport, 0});
    m.sample(t * kMs, s);
  }
  EXPECT_EQ(guard.count(), 0u);
}

TEST(KeyEvents, PressRepeatAndReleaseOfTheConfiguredKeys) {
  KeyEvents k;  // L locomotion, M manipulation, space motion mode
  hal::KeyState s;
  k.process({0, kEvKey, kKeyM, 1});
  k.process({0, kEvKey, 30 /* KEY_A */, 1});
  k.process({0, kEvSyn, kSynReport, 0});
  k.sample(0, s);
  EXPECT_TRUE(s.isHeld(hal::kKeyManipulation));
  EXPECT_FALSE(s.isHeld(hal::kKeyLocomotion));
  k.process({300 * kMs, kEvKey, kKeyM, 2});  // autorepeat: still held
  k.process({300 * kMs, kEvSyn, kSynReport, 0});
  k.sample(0, s);
  EXPECT_TRUE(s.isHeld(hal::kKeyManipulation));
  k.process({400 * kMs, kEvKey, kKeyM, 0});
  k.process({400 * kMs, kEvKey, kKeySpace, 1});
  k.process({400 * kMs, kEvSyn, kSynReport, 0});
  k.sample(0, s);
  EXPECT_FALSE(s.isHeld(hal::kKeyManipulation));
  EXPECT_TRUE(s.isHeld(hal::kKeyMotionMode));
  EXPECT_EQ(s.stamp, 400 * kMs);
  EXPECT_EQ(k.counters().ignored, 1u);
}

TEST(KeyEvents, AReleaseLostInADroppedFrameComesBackWithTheSync) {
  KeyEvents k;
  hal::KeyState s;
  k.process({0, kEvKey, kKeyL, 1});
  k.process({0, kEvSyn, kSynReport, 0});
  k.process({10 * kMs, kEvKey, kKeyL, 0});
  k.process({10 * kMs, kEvSyn, kSynDropped, 0});
  k.sample(0, s);
  EXPECT_TRUE(s.isHeld(hal::kKeyLocomotion)) << "the dropped frame's release is not applied…";
  k.process({11 * kMs, kEvKey, kKeyL, 0});  // …libevdev's sync delta says it is up
  k.process({11 * kMs, kEvSyn, kSynReport, 0});
  k.sample(0, s);
  EXPECT_FALSE(s.isHeld(hal::kKeyLocomotion));
}

}  // namespace
}  // namespace teleloco::evdev
