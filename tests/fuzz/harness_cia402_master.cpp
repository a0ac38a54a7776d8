// The CANopen master's receive path (hal/linux/cia402_base, hal/linux/canopen, docs/protocols.md
// §2): the CiA 402 base driver against four emulated drives on the in-memory bus, in lockstep
// (tests/support/base_rig.h), fed frames from the input beside the drives' own, through a
// transport that also reports the bus state the input sets (what error frames report: bus off,
// error passive). Input: a byte (bit 0: the injected frames start before the bring-up, among its
// boot-ups and SDO replies), then records: a frame (id, DLC, data), a cycle commanding four wheel
// speeds (any doubles), a bus state, a pause, a recover(). Checks: the bring-up succeeds or fails
// with a message; each read() accounts for every frame it took (frames_received) and files each at
// most once; the wheel velocities read are finite and a latched fault is reported; every frame the
// driver sends is a CAN 2.0A data frame, every RPDO1 within max_wheel_speed, and after a fault
// only quick stops; no allocation in read() and write().
#include "tests/fuzz/fuzz_support.h"

#include <cmath>
#include <deque>

#include "tests/support/base_rig.h"

namespace {

using namespace teleloco;
namespace co = canopen;

/// The driver's end of the bus: the input's frames first, then the bus's; every frame sent is
/// checked; the bus state as the input sets it.
class InjectingEnd final : public can::Transport {
 public:
  explicit InjectingEnd(can::Transport& inner) : inner_(inner) {}

  can::SendResult send(const can::Frame& f) override {
    FUZZ_CHECK(can::isStandardDataFrame(f), "the driver sends CAN 2.0A data frames");
    const std::uint8_t node = co::nodeOf(f, co::kRpdo1Base);
    std::uint16_t controlword = 0;
    std::int32_t target = 0;
    if (node != 0 && co::parseRpdo1(f, controlword, target)) {
      FUZZ_CHECK(std::abs(static_cast<double>(target)) <= max_units + 1.0, "an RPDO1 targets at most max_wheel_speed");
      if (faulted) FUZZ_CHECK(controlword == co::controlword::kQuickStop, "after a fault only quick stops go out");
    }
    return inner_.send(f);
  }
  bool receive(can::Frame& f) override {
    if (!injected_.empty()) {
      f = injected_.front();
      injected_.pop_front();
    } else if (!inner_.receive(f)) {
      return false;
    }
    ++delivered;
    return true;
  }
  const can::BusStatus& status() const override {
    status_ = inner_.status();
    status_.bus_off = status_.bus_off || bus_off;
    status_.error_passive = status_.error_passive || error_passive;
    return status_;
  }
  void inject(const can::Frame& f) {
    if (injected_.size() < 64) injected_.push_back(f);
  }

  double max_units = 0.0;      ///< max_wheel_speed in drive units
  bool faulted = false;        ///< set around a write() after a fault
  bool bus_off = false;
  bool error_passive = false;
  std::uint64_t delivered = 0;

 private:
  can::Transport& inner_;
  std::deque<can::Frame> injected_;
  mutable can::BusStatus status_{};
};

struct FuzzBus : sim::MemoryCanBus {
  InjectingEnd injecting{endpoint(1)};
  can::Transport& drivesEnd() { return endpoint(0); }
  can::Transport& baseEnd() { return injecting; }
};
using Rig = test::BasicBaseRig<FuzzBus>;

can::Frame readFrame(fuzz::Input& in) {
  can::Frame f;
  f.id = in.u16() & can::kStandardIdMask;
  f.dlc = static_cast<std::uint8_t>(in.u8() % 9);
  for (std::uint8_t& b : f.data) b = in.u8();
  return f;
}

std::uint64_t filed(const hal::Cia402Counters& c) {
  return c.tpdos + c.heartbeats + c.emcys + c.malformed + c.unexpected;
}

void cycle(Rig& rig, InjectingEnd& end, const hal::BaseCommand& command) {
  rig.clock.sleepUntil(rig.clock.now() + rig.cycle_period);
  const hal::Cia402Counters before = rig.base.counters();
  const std::uint64_t delivered = end.delivered;
  hal::BaseState state;
  {
    fuzz::NoAllocation guard("Cia402Base::read");
    (void)rig.base.read(state);
  }
  const hal::Cia402Counters& after = rig.base.counters();
  const std::uint64_t taken = end.delivered - delivered;
  FUZZ_CHECK(after.frames_received - before.frames_received == taken, "read() accounts for every frame it takes");
  FUZZ_CHECK(filed(after) - filed(before) <= taken, "and files each at most once");
  for (const double v : state.wheel_velocity) FUZZ_CHECK(std::isfinite(v), "wheel velocities read are finite");
  if (rig.base.fault() != hal::BaseFault::kNone) FUZZ_CHECK(state.faults != 0, "a latched fault is reported");
  end.faulted = rig.base.fault() != hal::BaseFault::kNone;
  {
    fuzz::NoAllocation guard("Cia402Base::write");
    (void)rig.base.write(command);
  }
  end.faulted = false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  Rig rig;
  InjectingEnd& end = rig.bus.injecting;
  end.max_units = hal::Cia402BaseSettings{}.max_wheel_speed * rig.base.unitsPerRadPerSecond();
  const bool early = (in.u8() & 1u) != 0;
  if (early) {
    for (int i = 0; i < 16 && in.remaining() >= 11; ++i) end.inject(readFrame(in));
  }
  if (!rig.bringUp()) FUZZ_CHECK(rig.base.error()[0] != '\0', "a failed bring-up says why");
  for (int records = 0; records < 64 && !in.empty(); ++records) {
    switch (in.u8() % 5) {
      case 0: end.inject(readFrame(in)); break;
      case 1: {
        hal::BaseCommand command;
        for (double& w : command.wheel_velocity) w = in.f64();
        cycle(rig, end, command);
        break;
      }
      case 2: {
        const std::uint8_t bits = in.u8();
        end.bus_off = (bits & 1u) != 0;
        end.error_passive = (bits & 2u) != 0;
        break;
      }
      case 3: rig.clock.sleepUntil(rig.clock.now() + in.u8() * hal::kMillisecond); break;
      default:
        if (rig.base.fault() != hal::BaseFault::kNone && rig.base.recover() != hal::Status::kOk) {
          FUZZ_CHECK(rig.base.error()[0] != '\0', "a failed recovery says why");
        }
        break;
    }
  }
  return 0;
}
