// The evdev event processing (hal/linux/evdev_events): a 3D mouse's and a keyboard's event
// streams (SYN_REPORT frames, SYN_DROPPED, axes, buttons, keys, anything else) into their held
// states, which the operator's station (StationRig, mouse interface) reads each tick. Input: a
// byte (bit 0: absolute axes, with six fuzzed ranges; a range the driver would refuse keeps the
// default), then events of 8 bytes: a delay in 0.5 ms, type, code (2 bytes), value (4 bytes). The
// station ticks at 1 ms, kept engaged by a live robot; before each tick both processors take the
// events due and are sampled. Checks: finite axes, a stamp that is no event's future, only the
// four keys held, counters that never fall, and every tick's outputs (StationRig: every command
// valid, the base twist within the mapping's maximum); no allocation in process() and sample().
#define TELELOCO_FUZZ_TELEOP_RIGS
#include "tests/fuzz/fuzz_support.h"

#include <cmath>

#include "hal/linux/evdev_events.h"

namespace {

using namespace teleloco;

constexpr int kMaxTicks = 400;
constexpr int kStatusEvery = 10;  ///< ticks between the robot's statuses (T1 is 20 ms)

bool counted(const evdev::EventCounters& now, const evdev::EventCounters& before) {
  return now.reports >= before.reports && now.dropped >= before.dropped && now.discarded >= before.discarded &&
         now.ignored >= before.ignored;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  evdev::MouseEventSettings settings;
  if ((in.u8() & 1u) != 0) {
    settings.kind = evdev::AxisKind::kAbsolute;
    for (evdev::AxisRange& range : settings.ranges) {
      const auto minimum = static_cast<std::int32_t>(in.u32());
      const auto maximum = static_cast<std::int32_t>(in.u32());
      if (maximum > minimum) range = {minimum, maximum};  // else the driver refuses the device
    }
  }
  evdev::MouseEvents mouse(settings);
  evdev::KeyEvents keys;
  fuzz::StationRig rig(exec::OperatorInterface::kMouse);

  bool have_event = false;
  evdev::Event next;
  hal::Nanoseconds time = rig.now();
  std::uint64_t status_id = 1;
  for (int tick = 0; tick < kMaxTicks && (have_event || !in.empty() || tick % 40 != 0); ++tick) {
    const hal::Nanoseconds now = rig.now();
    const evdev::EventCounters mouse_before = mouse.counters(), keys_before = keys.counters();
    {
      fuzz::NoAllocation guard("the evdev event processing");
      while (true) {
        if (!have_event && in.remaining() >= 8) {
          time += in.u8() * (hal::kMillisecond / 2);
          next.time = time;
          next.type = in.u8();
          next.code = in.u16();
          next.value = static_cast<std::int32_t>(in.u32());
          have_event = true;
        }
        if (!have_event || next.time > now) break;
        mouse.process(next);
        keys.process(next);
        have_event = false;
      }
      mouse.sample(now, rig.mouse());
      keys.sample(now, rig.keys());
    }
    if (in.remaining() < 8 && !have_event) (void)in.rest();
    FUZZ_CHECK(counted(mouse.counters(), mouse_before) && counted(keys.counters(), keys_before),
               "the event counters never fall");
    for (const double axis : rig.mouse().axes) FUZZ_CHECK(std::isfinite(axis), "the mouse's axes are finite");
    FUZZ_CHECK(rig.mouse().stamp <= now && rig.keys().stamp <= now, "a stamp is no event's future");
    FUZZ_CHECK((rig.keys().held >> hal::kKeyCount) == 0, "only the four keys can be held");
    if (tick % kStatusEvery == 0) rig.sendStatus(status_id++);
    rig.tick();
  }
  return 0;
}
