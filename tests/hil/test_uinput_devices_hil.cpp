// The emulated 3D mouse and keyboard (sim_hal/devices/uinput_devices.h) read back through
// evdev with libevdev, as the evdev drivers read them: ids, name and capabilities; what a report
// delivers, and what the kernel drops (REL zeros, unchanged ABS values, unchanged keys, empty
// frames); unplug; the feeder's alternating groups; SYN_DROPPED when a reader falls behind; the
// time stamps' clock. These are the facts the drivers are written against.
// Needs /dev/uinput: runs in the qemu guest (toolchain/hil/guest.sh), skips elsewhere (fails in
// the guest). Guest time is unreliable, so time bounds are loose.

#include "sim_hal/devices/uinput_devices.h"

#include <fcntl.h>
#include <libevdev/libevdev-uinput.h>
#include <libevdev/libevdev.h>
#include <linux/input.h>
#include <poll.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace teleloco::test {
namespace {

using sim::AxisKind;
using sim::SpaceMouseFeeder;
using sim::UinputKeyboard;
using sim::UinputMouse;
using sim::UinputMouseSettings;
using Clock = std::chrono::steady_clock;

constexpr int kLooseTimeoutMs = 2000;  // evdev delivers within the write() that sends the event

/// Why uinput cannot be used here, or "" if it can.
std::string uinputUnavailable() {
  if (::access("/dev/uinput", F_OK) != 0) {
    return std::string("no /dev/uinput (") + std::strerror(errno) +
           "); run the hil tests in the guest: bash toolchain/hil/run_hil_tests.sh";
  }
  if (::access("/dev/uinput", W_OK) != 0) {
    return std::string("no write access to /dev/uinput (") + std::strerror(errno) + ")";
  }
  return {};
}

/// Skips where uinput is missing, except in the guest (guest.sh sets HIL_GUEST), which exists
/// to have it: there a missing facility fails.
class UinputHil : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string why = uinputUnavailable();
    if (why.empty()) return;
    if (std::getenv("HIL_GUEST") != nullptr) FAIL() << "in the HIL guest: " << why;
    GTEST_SKIP() << why;
  }
};

struct Ev {
  unsigned type;
  unsigned code;
  int value;
  bool operator==(const Ev&) const = default;
};

std::ostream& operator<<(std::ostream& os, const Ev& e) {
  const char* t = libevdev_event_type_get_name(e.type);
  const char* c = libevdev_event_code_get_name(e.type, e.code);
  return os << (t ? t : "?") << "/" << (c ? c : "?") << "=" << e.value;
}

std::string show(const std::vector<Ev>& evs) {
  std::string s;
  for (const Ev& e : evs) {
    std::ostringstream os;
    os << e;
    s += os.str() + " ";
  }
  return s;
}

/// A reader as the evdev driver is one: the devnode opened O_RDONLY|O_NONBLOCK under libevdev.
class Reader {
 public:
  explicit Reader(const char* devnode) {
    fd_ = ::open(devnode, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) {
      throw std::runtime_error(std::string("open ") + devnode + ": " + std::strerror(errno));
    }
    const int rc = libevdev_new_from_fd(fd_, &dev_);
    if (rc < 0) {
      ::close(fd_);
      throw std::runtime_error(std::string("libevdev_new_from_fd: ") + std::strerror(-rc));
    }
  }
  ~Reader() {
    libevdev_free(dev_);
    ::close(fd_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  libevdev* dev() const { return dev_; }
  int fd() const { return fd_; }

  /// Waits (≤ timeout) until something is readable, then returns every pending event up to
  /// -EAGAIN. Counts SYN_DROPPED (status SYNC) and resynchronises as a driver should; the
  /// sync deltas are not returned. last_rc: the status that ended the read (-EAGAIN normally).
  std::vector<Ev> drain(int timeout_ms = 100) {
    std::vector<Ev> out;
    pollfd p{fd_, POLLIN, 0};
    ::poll(&p, 1, timeout_ms);
    input_event ev{};
    for (;;) {
      int rc = libevdev_next_event(dev_, LIBEVDEV_READ_FLAG_NORMAL, &ev);
      if (rc == LIBEVDEV_READ_STATUS_SYNC) {
        ++syncs;
        while (rc == LIBEVDEV_READ_STATUS_SYNC) {
          rc = libevdev_next_event(dev_, LIBEVDEV_READ_FLAG_SYNC, &ev);
          if (rc == LIBEVDEV_READ_STATUS_SYNC) ++sync_deltas;
        }
        continue;  // rc == -EAGAIN: the sync is done, back to normal reading
      }
      if (rc != LIBEVDEV_READ_STATUS_SUCCESS) {
        last_rc = rc;
        return out;
      }
      out.push_back({ev.type, ev.code, ev.value});
      times.push_back(ev.time);
    }
  }
  /// Reads until n events arrived or the loose timeout passed.
  std::vector<Ev> await(std::size_t n) {
    std::vector<Ev> out;
    const auto deadline = Clock::now() + std::chrono::milliseconds(kLooseTimeoutMs);
    while (out.size() < n && Clock::now() < deadline) {
      const std::vector<Ev> more = drain(10);
      out.insert(out.end(), more.begin(), more.end());
      if (last_rc != -EAGAIN) break;
    }
    return out;
  }

  int syncs = 0;
  int sync_deltas = 0;
  int last_rc = 0;
  std::vector<timeval> times;

 private:
  int fd_ = -1;
  libevdev* dev_ = nullptr;
};

constexpr Ev kSyn{EV_SYN, SYN_REPORT, 0};

std::vector<std::vector<Ev>> splitFrames(const std::vector<Ev>& evs) {
  std::vector<std::vector<Ev>> frames(1);
  for (const Ev& e : evs) {
    if (e == kSyn) {
      frames.emplace_back();
    } else {
      frames.back().push_back(e);
    }
  }
  frames.pop_back();  // whatever follows the last SYN_REPORT is not a frame (yet)
  return frames;
}

double monotonicSeconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}
double realtimeSeconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}
double seconds(const timeval& t) {
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_usec) * 1e-6;
}

UinputMouseSettings absSettings() {
  UinputMouseSettings s;
  s.name = "teleloco test SpaceMouse (ABS)";
  s.axes = AxisKind::kAbsolute;
  return s;
}

// --- Identity and capabilities

TEST_F(UinputHil, RelMouseHasTheIdsNameAndCapabilitiesOfTheSpaceMouse) {
  const auto t0 = Clock::now();
  UinputMouse mouse;
  const double create_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  std::printf("UinputMouse created with %s in %.2f ms\n", mouse.devnode(), create_ms);
  EXPECT_EQ(std::string(mouse.devnode()).rfind("/dev/input/event", 0), 0u) << mouse.devnode();
  EXPECT_EQ(mouse.writeFailures(), 0u);

  Reader r(mouse.devnode());
  libevdev* d = r.dev();
  EXPECT_STREQ(libevdev_get_name(d), "3Dconnexion SpaceMouse Compact");
  EXPECT_EQ(libevdev_get_id_bustype(d), BUS_USB);
  EXPECT_EQ(libevdev_get_id_vendor(d), 0x256f);
  EXPECT_EQ(libevdev_get_id_product(d), 0xc635);
  EXPECT_TRUE(libevdev_has_event_type(d, EV_REL));
  EXPECT_FALSE(libevdev_has_event_type(d, EV_ABS));
  for (unsigned code = REL_X; code <= REL_RZ; ++code)
    EXPECT_TRUE(libevdev_has_event_code(d, EV_REL, code)) << code;
  EXPECT_FALSE(libevdev_has_event_code(d, EV_REL, REL_WHEEL));
  EXPECT_TRUE(libevdev_has_event_code(d, EV_KEY, BTN_0));
  EXPECT_TRUE(libevdev_has_event_code(d, EV_KEY, BTN_1));
  EXPECT_FALSE(libevdev_has_event_code(d, EV_KEY, BTN_2));
  EXPECT_TRUE(libevdev_has_event_code(d, EV_MSC, MSC_SCAN));
}

TEST_F(UinputHil, AbsMouseHasSixAxesOfPlusMinus350) {
  UinputMouse mouse(absSettings());
  Reader r(mouse.devnode());
  libevdev* d = r.dev();
  EXPECT_STREQ(libevdev_get_name(d), "teleloco test SpaceMouse (ABS)");
  EXPECT_TRUE(libevdev_has_event_type(d, EV_ABS));
  EXPECT_FALSE(libevdev_has_event_type(d, EV_REL));
  for (unsigned code = ABS_X; code <= ABS_RZ; ++code) {
    const input_absinfo* a = libevdev_get_abs_info(d, code);
    ASSERT_NE(a, nullptr) << code;
    EXPECT_EQ(a->minimum, -350) << code;
    EXPECT_EQ(a->maximum, 350) << code;
    EXPECT_EQ(a->fuzz, 0) << code;  // a fuzz would make the kernel filter small changes
    EXPECT_EQ(a->flat, 0) << code;
    EXPECT_EQ(a->value, 0) << code;
  }
  EXPECT_FALSE(libevdev_has_event_code(d, EV_ABS, ABS_MISC));
  EXPECT_TRUE(libevdev_has_event_code(d, EV_KEY, BTN_0));
  EXPECT_TRUE(libevdev_has_event_code(d, EV_KEY, BTN_1));
}

TEST_F(UinputHil, TheDevnodeExistsWhenUinputCreateReturns) {
  // Without udev, devtmpfs makes /dev/input/eventN; this checks whether a reader must wait.
  libevdev* tmpl = libevdev_new();
  libevdev_set_name(tmpl, "teleloco devnode timing");
  libevdev_enable_event_code(tmpl, EV_KEY, BTN_0, nullptr);
  libevdev_uinput* ui = nullptr;
  ASSERT_EQ(libevdev_uinput_create_from_device(tmpl, LIBEVDEV_UINPUT_OPEN_MANAGED, &ui), 0);
  const char* node = libevdev_uinput_get_devnode(ui);
  struct stat st {};
  const bool at_once = node != nullptr && ::stat(node, &st) == 0;
  std::printf("devnode %s: %s right after libevdev_uinput_create_from_device\n",
              node ? node : "(none in sysfs)", at_once ? "exists" : "missing");
  libevdev_uinput_destroy(ui);
  libevdev_free(tmpl);
  EXPECT_NE(node, nullptr);
}

TEST_F(UinputHil, TwoMiceGetTwoNodes) {
  UinputMouse a;
  UinputMouse b(absSettings());
  EXPECT_STRNE(a.devnode(), b.devnode());
}

// --- What a report delivers

TEST_F(UinputHil, RelReportIsItsGroupThenSynReport) {
  UinputMouse mouse;
  Reader r(mouse.devnode());
  mouse.report({10, -20, 30, 40, -50, 60}, true, false);
  EXPECT_EQ(r.await(4), (std::vector<Ev>{{EV_REL, REL_X, 10}, {EV_REL, REL_Y, -20},
                                          {EV_REL, REL_Z, 30}, kSyn}));
  mouse.report({10, -20, 30, 40, -50, 60}, false, true);
  EXPECT_EQ(r.await(4), (std::vector<Ev>{{EV_REL, REL_RX, 40}, {EV_REL, REL_RY, -50},
                                          {EV_REL, REL_RZ, 60}, kSyn}));
  mouse.report({1, 2, 3, 4, 5, 6}, true, true);
  // Synchronous: evdev holds the whole frame before write() returns, no waiting needed.
  EXPECT_EQ(r.drain(0), (std::vector<Ev>{{EV_REL, REL_X, 1}, {EV_REL, REL_Y, 2},
                                          {EV_REL, REL_Z, 3}, {EV_REL, REL_RX, 4},
                                          {EV_REL, REL_RY, 5}, {EV_REL, REL_RZ, 6}, kSyn}));
  EXPECT_EQ(r.last_rc, -EAGAIN);
  EXPECT_EQ(r.syncs, 0);
  EXPECT_EQ(mouse.writeFailures(), 0u);
}

TEST_F(UinputHil, RelRepeatsAHeldValueButNeverDeliversAZero) {
  UinputMouse mouse;
  Reader r(mouse.devnode());
  mouse.report({0, 7, 0, 0, 0, 0}, true, false);  // the zeros are not written
  EXPECT_EQ(r.await(2), (std::vector<Ev>{{EV_REL, REL_Y, 7}, kSyn}));
  mouse.report({0, 7, 0, 0, 0, 0}, true, false);  // REL has no state: the same value again
  EXPECT_EQ(r.await(2), (std::vector<Ev>{{EV_REL, REL_Y, 7}, kSyn}));

  // A zero written anyway is dropped by the kernel, and so is the SYN_REPORT left alone:
  // a hand returning to rest produces no event at all on a REL device.
  mouse.raw(EV_REL, REL_X, 0);
  mouse.raw(EV_SYN, SYN_REPORT, 0);
  mouse.report({0, 0, 0, 0, 0, 0}, true, true);
  EXPECT_EQ(r.drain(), std::vector<Ev>{});
  // Codes the device does not have are dropped as well.
  mouse.raw(EV_REL, REL_WHEEL, 1);
  mouse.raw(EV_ABS, ABS_X, 5);
  mouse.raw(EV_SYN, SYN_REPORT, 0);
  EXPECT_EQ(r.drain(), std::vector<Ev>{});
  // MSC_SCAN (as hid-generic sends it before a button) passes.
  mouse.raw(EV_MSC, MSC_SCAN, 0x90001);
  mouse.raw(EV_SYN, SYN_REPORT, 0);
  EXPECT_EQ(r.await(2), (std::vector<Ev>{{EV_MSC, MSC_SCAN, 0x90001}, kSyn}));
  EXPECT_EQ(r.syncs, 0);
}

TEST_F(UinputHil, AbsDeliversOnlyChangedValuesClampedToTheRange) {
  UinputMouse mouse(absSettings());
  Reader r(mouse.devnode());
  // Y and Z stay 0, their initial value: dropped.
  mouse.report({100, 0, 0, 0, 0, 0}, true, false);
  EXPECT_EQ(r.await(2), (std::vector<Ev>{{EV_ABS, ABS_X, 100}, kSyn}));
  // The same report again changes nothing: no event, not even SYN_REPORT.
  mouse.report({100, 0, 0, 0, 0, 0}, true, false);
  EXPECT_EQ(r.drain(), std::vector<Ev>{});
  // Out of range: clamped by the device (the kernel would pass it unclamped).
  mouse.report({1000, -1000, 5, -9999, 0, 0}, true, true);
  EXPECT_EQ(r.await(5), (std::vector<Ev>{{EV_ABS, ABS_X, 350}, {EV_ABS, ABS_Y, -350},
                                          {EV_ABS, ABS_Z, 5}, {EV_ABS, ABS_RX, -350}, kSyn}));
  EXPECT_EQ(libevdev_get_event_value(r.dev(), EV_ABS, ABS_X), 350);
  // Return to rest: on ABS the zero is a change, and is delivered.
  mouse.report({0, 0, 0, 0, 0, 0}, true, true);
  EXPECT_EQ(r.await(5), (std::vector<Ev>{{EV_ABS, ABS_X, 0}, {EV_ABS, ABS_Y, 0},
                                          {EV_ABS, ABS_Z, 0}, {EV_ABS, ABS_RX, 0}, kSyn}));
  // The dedup is the device's, not the reader's: a reader opened now sees the state in
  // EVIOCGABS and no event for a value the device already has.
  mouse.report({0, 0, 0, 0, 0, 42}, false, true);
  (void)r.await(2);
  Reader late(mouse.devnode());
  EXPECT_EQ(libevdev_get_event_value(late.dev(), EV_ABS, ABS_RZ), 42);
  mouse.report({0, 0, 0, 0, 0, 42}, false, true);
  EXPECT_EQ(late.drain(), std::vector<Ev>{});
  EXPECT_EQ(r.syncs + late.syncs, 0);
}

TEST_F(UinputHil, ButtonsDeliverChangesOnly) {
  UinputMouse mouse;
  Reader r(mouse.devnode());
  mouse.buttons(true, false);
  EXPECT_EQ(r.await(2), (std::vector<Ev>{{EV_KEY, BTN_0, 1}, kSyn}));
  mouse.buttons(true, true);
  EXPECT_EQ(r.await(2), (std::vector<Ev>{{EV_KEY, BTN_1, 1}, kSyn}));
  mouse.buttons(true, true);  // unchanged: nothing
  EXPECT_EQ(r.drain(), std::vector<Ev>{});
  mouse.buttons(false, false);
  EXPECT_EQ(r.await(3), (std::vector<Ev>{{EV_KEY, BTN_0, 0}, {EV_KEY, BTN_1, 0}, kSyn}));
  EXPECT_EQ(libevdev_get_event_value(r.dev(), EV_KEY, BTN_0), 0);
}

// --- The keyboard

TEST_F(UinputHil, KeyboardHasItsKeysAndDeliversPressAndRelease) {
  UinputKeyboard kb;
  Reader r(kb.devnode());
  libevdev* d = r.dev();
  EXPECT_STREQ(libevdev_get_name(d), "teleloco test keyboard");
  EXPECT_TRUE(libevdev_has_event_code(d, EV_KEY, KEY_L));
  EXPECT_TRUE(libevdev_has_event_code(d, EV_KEY, KEY_M));
  EXPECT_TRUE(libevdev_has_event_code(d, EV_KEY, KEY_SPACE));
  EXPECT_FALSE(libevdev_has_event_code(d, EV_KEY, KEY_A));
  EXPECT_FALSE(libevdev_has_event_type(d, EV_REP));

  kb.press(KEY_L, true);
  EXPECT_EQ(r.await(2), (std::vector<Ev>{{EV_KEY, KEY_L, 1}, kSyn}));
  EXPECT_EQ(libevdev_get_event_value(d, EV_KEY, KEY_L), 1);
  kb.press(KEY_L, true);  // already down: dropped
  EXPECT_EQ(r.drain(), std::vector<Ev>{});
  kb.press(KEY_SPACE, true);
  kb.press(KEY_L, false);
  EXPECT_EQ(r.await(4), (std::vector<Ev>{{EV_KEY, KEY_SPACE, 1}, kSyn, {EV_KEY, KEY_L, 0}, kSyn}));
  kb.press(KEY_A, true);  // not one of its keys: dropped
  EXPECT_EQ(r.drain(), std::vector<Ev>{});
  // An autorepeat (value 2) passes even without EV_REP; a driver must not take it as a press.
  kb.raw(EV_KEY, KEY_SPACE, 2);
  kb.raw(EV_SYN, SYN_REPORT, 0);
  EXPECT_EQ(r.await(2), (std::vector<Ev>{{EV_KEY, KEY_SPACE, 2}, kSyn}));
  kb.press(KEY_SPACE, false);
  EXPECT_EQ(r.await(2), (std::vector<Ev>{{EV_KEY, KEY_SPACE, 0}, kSyn}));
  EXPECT_EQ(kb.writeFailures(), 0u);
}

// --- Unplug

TEST_F(UinputHil, DestroyingTheDeviceIsAnUnplugForTheReader) {
  auto mouse = std::make_unique<UinputMouse>();
  const std::string node = mouse->devnode();
  Reader r(node.c_str());
  mouse->report({1, 2, 3, 0, 0, 0}, true, false);  // queued, not read
  mouse.reset();
  pollfd p{r.fd(), POLLIN, 0};
  ASSERT_EQ(::poll(&p, 1, kLooseTimeoutMs), 1);
  std::printf("poll after unplug: revents 0x%x (POLLIN 0x%x, POLLERR 0x%x, POLLHUP 0x%x)\n",
              static_cast<unsigned>(p.revents), POLLIN, POLLERR, POLLHUP);
  EXPECT_NE(p.revents & (POLLERR | POLLHUP), 0);
  input_event ev{};
  const int rc = libevdev_next_event(r.dev(), LIBEVDEV_READ_FLAG_NORMAL, &ev);
  EXPECT_EQ(rc, -ENODEV) << "the 4 queued events are lost, the read fails at once";
  EXPECT_EQ(libevdev_next_event(r.dev(), LIBEVDEV_READ_FLAG_NORMAL, &ev), -ENODEV);
  struct stat st {};
  const auto deadline = Clock::now() + std::chrono::milliseconds(kLooseTimeoutMs);
  while (::stat(node.c_str(), &st) == 0 && Clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_NE(::stat(node.c_str(), &st), 0) << node << " still exists after the unplug";
}

// --- The feeder

TEST_F(UinputHil, FeederAlternatesTranslationAndRotationEvery8ms) {
  UinputMouse mouse;
  Reader r(mouse.devnode());
  SpaceMouseFeeder feeder(mouse);
  feeder.set({10, 20, 30, 40, 50, 60}, {false, false});
  const auto start = Clock::now();
  const auto ns = [&] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count();
  };
  std::vector<Ev> got;
  bool pressed = false;
  hal::Nanoseconds last_tick = 0;
  while (ns() < 400 * hal::kMillisecond) {
    if (!pressed && ns() > 200 * hal::kMillisecond) {
      feeder.set({10, 20, 30, 40, 50, 60}, {true, false});
      pressed = true;
    }
    last_tick = ns();
    feeder.tick(last_tick);
    const std::vector<Ev> more = r.drain(0);
    got.insert(got.end(), more.begin(), more.end());
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const std::vector<Ev> rest = r.drain();
  got.insert(got.end(), rest.begin(), rest.end());
  ASSERT_EQ(r.syncs, 0);

  const std::vector<Ev> translation{{EV_REL, REL_X, 10}, {EV_REL, REL_Y, 20}, {EV_REL, REL_Z, 30}};
  const std::vector<Ev> rotation{{EV_REL, REL_RX, 40}, {EV_REL, REL_RY, 50}, {EV_REL, REL_RZ, 60}};
  const std::vector<Ev> button{{EV_KEY, BTN_0, 1}};
  int reports = 0;
  int buttons = 0;
  bool expect_translation = true;
  for (const auto& frame : splitFrames(got)) {
    if (frame == button) {
      ++buttons;
      continue;
    }
    ASSERT_EQ(frame, expect_translation ? translation : rotation)
        << "report " << reports << ": " << show(frame);
    expect_translation = !expect_translation;
    ++reports;
  }
  EXPECT_EQ(buttons, 1);
  EXPECT_EQ(static_cast<std::uint64_t>(reports), feeder.reportsSent());
  // Every 8 ms slot up to the last tick was either sent or skipped (after a stall of the guest).
  EXPECT_EQ(feeder.reportsSent() + feeder.reportsSkipped(),
            static_cast<std::uint64_t>(last_tick / SpaceMouseFeeder::kPeriod + 1));
  std::printf("feeder: %llu reports, %llu skipped in 400 ms\n",
              static_cast<unsigned long long>(feeder.reportsSent()),
              static_cast<unsigned long long>(feeder.reportsSkipped()));
  // Loose: over the run the frames came at about 8 ms, not in one burst.
  ASSERT_GE(r.times.size(), 2u);
  const double span = seconds(r.times.back()) - seconds(r.times.front());
  EXPECT_GT(span, 0.2) << "frames in a burst";
  EXPECT_EQ(mouse.writeFailures(), 0u);
}

TEST_F(UinputHil, FeederOnAbsSendsAHeldDeflectionOnceAndCatchesUpAfterAStall) {
  UinputMouse mouse(absSettings());
  Reader r(mouse.devnode());
  SpaceMouseFeeder feeder(mouse);
  feeder.set({100, 0, 0, 0, 0, -200}, {false, false});
  hal::Nanoseconds now = 0;
  for (int i = 0; i < 80; ++i, now += hal::kMillisecond) feeder.tick(now);  // 10 reports
  EXPECT_EQ(feeder.reportsSent(), 10u);
  // Held still: the kernel passes each value once, then nothing.
  EXPECT_EQ(r.await(4),
            (std::vector<Ev>{{EV_ABS, ABS_X, 100}, kSyn, {EV_ABS, ABS_RZ, -200}, kSyn}));
  EXPECT_EQ(r.drain(), std::vector<Ev>{});

  // A stall of 100 ms: two reports catch up, the other slots are skipped on the same grid.
  now += 100 * hal::kMillisecond;
  feeder.tick(now);
  EXPECT_EQ(feeder.reportsSent(), 12u);
  EXPECT_EQ(feeder.reportsSent() + feeder.reportsSkipped(), 10u + 100u / 8u + 1u);
  // NaN counts as rest; a value beyond int is clamped, then to the axis range.
  feeder.set({std::nan(""), 1e12, 0, 0, 0, 0}, {false, false});
  for (int i = 0; i < 16; ++i, now += hal::kMillisecond) feeder.tick(now);
  // The next slot is a translation report, then a rotation report brings RZ back to rest.
  EXPECT_EQ(r.await(5), (std::vector<Ev>{{EV_ABS, ABS_X, 0}, {EV_ABS, ABS_Y, 350}, kSyn,
                                          {EV_ABS, ABS_RZ, 0}, kSyn}));
}

// --- A reader that falls behind

TEST_F(UinputHil, AReaderThatFallsBehindGetsSynDropped) {
  UinputMouse mouse;
  // The smallest number of unread 3-axis reports (4 events each) that overflows the buffer.
  int threshold = 0;
  for (int n = 1; n <= 200 && threshold == 0; ++n) {
    Reader r(mouse.devnode());
    for (int i = 0; i < n; ++i) mouse.report({1, 1, 1, 1, 1, 1}, i % 2 == 0, i % 2 == 1);
    (void)r.drain();
    if (r.syncs > 0) threshold = n;
  }
  std::printf("SYN_DROPPED from %d unread reports of 4 events (%d events) on\n", threshold,
              threshold * 4);
  EXPECT_GT(threshold, 8) << "the evdev buffer holds at least 64 events";

  // The keyboard's buffer (no axes: the kernel's minimum), in presses and releases of 2 events.
  UinputKeyboard kb;
  int kb_threshold = 0;
  for (int n = 1; n <= 200 && kb_threshold == 0; ++n) {
    Reader k(kb.devnode());
    for (int i = 0; i < n; ++i) kb.press(KEY_L, i % 2 == 0);
    (void)k.drain();
    if (k.syncs > 0) kb_threshold = n;
    if (n % 2 == 1) kb.press(KEY_L, false);  // start the next round released
  }
  std::printf("keyboard: SYN_DROPPED from %d unread key events + SYN (%d events) on\n",
              kb_threshold, kb_threshold * 2);
  EXPECT_GT(kb_threshold, 8);

  // 2000 reports unread: SYN_DROPPED. libevdev then reads and discards everything the kernel
  // still holds (it is older than the state it fetches with EVIOCG*) and syncs the state;
  // a REL axis has no state, so there is no delta either: the motion of those reports is gone.
  Reader r(mouse.devnode());
  for (int i = 0; i < 2000; ++i) mouse.report({i + 1, 1, 1, 1, 1, 1}, true, false);
  const std::vector<Ev> got = r.drain();
  std::printf("2000 reports: %d SYN_DROPPED, %zu events read after it, %d sync deltas\n", r.syncs,
              got.size(), r.sync_deltas);
  EXPECT_EQ(r.syncs, 1);
  EXPECT_EQ(r.last_rc, -EAGAIN);
  EXPECT_EQ(got, std::vector<Ev>{}) << show(got);
  EXPECT_EQ(r.sync_deltas, 0);
  // Reading goes on normally with the next report.
  mouse.report({5, 0, 0, 0, 0, 0}, true, false);
  EXPECT_EQ(r.await(2), (std::vector<Ev>{{EV_REL, REL_X, 5}, kSyn}));
  EXPECT_EQ(mouse.writeFailures(), 0u) << "uinput never blocks the writer";
}

TEST_F(UinputHil, AfterSynDroppedLibevdevHasTheDevicesAbsState) {
  UinputMouse mouse(absSettings());
  Reader r(mouse.devnode());
  for (int i = 0; i < 2000; ++i) mouse.report({i % 300, -(i % 300), 0, 0, 0, 0}, true, false);
  mouse.report({123, -45, 6, 0, 0, 0}, true, false);
  mouse.buttons(true, false);
  (void)r.drain();
  EXPECT_GE(r.syncs, 1);
  EXPECT_EQ(libevdev_get_event_value(r.dev(), EV_ABS, ABS_X), 123);
  EXPECT_EQ(libevdev_get_event_value(r.dev(), EV_ABS, ABS_Y), -45);
  EXPECT_EQ(libevdev_get_event_value(r.dev(), EV_ABS, ABS_Z), 6);
  EXPECT_EQ(libevdev_get_event_value(r.dev(), EV_KEY, BTN_0), 1);
}

// --- Time stamps

TEST_F(UinputHil, TimeStampsAreRealtimeUnlessTheReaderAsksForMonotonic) {
  UinputMouse mouse;
  Reader wall(mouse.devnode());
  Reader mono(mouse.devnode());
  ASSERT_EQ(libevdev_set_clock_id(mono.dev(), CLOCK_MONOTONIC), 0);
  mouse.report({1, 0, 0, 0, 0, 0}, true, false);
  const double now_mono = monotonicSeconds();
  const double now_wall = realtimeSeconds();
  ASSERT_EQ(wall.await(2).size(), 2u);
  ASSERT_EQ(mono.await(2).size(), 2u);
  std::printf("stamp - now: realtime %.6f s, monotonic %.6f s\n",
              seconds(wall.times.front()) - now_wall, seconds(mono.times.front()) - now_mono);
  EXPECT_NEAR(seconds(wall.times.front()), now_wall, 5.0);
  EXPECT_NEAR(seconds(mono.times.front()), now_mono, 5.0);
  EXPECT_LE(seconds(mono.times.front()), now_mono);
}

// --- Errors

TEST(UinputDevices, AMissingUinputIsAClearStartUpError) {
  if (::access("/dev/uinput", F_OK) == 0) GTEST_SKIP() << "this machine has /dev/uinput";
  try {
    UinputMouse mouse;
    FAIL() << "created without /dev/uinput";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("3Dconnexion SpaceMouse Compact"), std::string::npos) << what;
    EXPECT_NE(what.find(std::strerror(ENOENT)), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace teleloco::test
