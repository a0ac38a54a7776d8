// The drive emulator's receive path (sim_hal/devices/cia402_drives, docs/protocols.md §2): four
// CiA 402 drives behind the CAN-over-UDP transport of a HIL world (hal/linux/udp_can), fed
// datagrams from a peer on 127.0.0.1 — NMT, SYNC, SDO, PDOs, heartbeats, error, extended and
// remote frames, malformed datagrams. Input: records of a size byte, a step byte (milliseconds
// the drives then run, 1–32) and the datagram. Checks: the transport accounts for every datagram
// once; every frame the drives send is one the wire carries and decodes back; each drive's NMT and
// power states are states of the standards, its mode display one it supports, its commanded speed
// finite and within what its 32-bit target can ask; no allocation in step().
#include "tests/fuzz/fuzz_support.h"

#include <cmath>
#include <limits>
#include <numbers>

#include "hal/linux/udp_can.h"
#include "sim_hal/devices/cia402_drives.h"

namespace {

using namespace teleloco;
namespace co = canopen;

bool knownNmt(co::NmtState s) {
  return s == co::NmtState::kBootUp || s == co::NmtState::kStopped || s == co::NmtState::kOperational ||
         s == co::NmtState::kPreOperational;
}

void checkDrives(const sim::Cia402Drives& drives, const sim::Cia402Settings& settings) {
  const double units_per_rad = settings.gear_ratio * settings.encoder_counts_per_rev / (2 * std::numbers::pi);
  const double max_speed = static_cast<double>(std::numeric_limits<std::int32_t>::max()) / units_per_rad;
  for (int w = 0; w < sim::Cia402Drives::kWheels; ++w) {
    FUZZ_CHECK(knownNmt(drives.nmtState(w)), "an NMT state of CiA 301");
    FUZZ_CHECK(drives.powerState(w) != co::PowerState::kUnknown, "a power state of CiA 402");
    const std::int8_t mode = drives.modeDisplay(w);
    FUZZ_CHECK(mode == 0 || mode == co::kModeProfileVelocity || mode == co::kModeCyclicSynchronousVelocity,
               "a mode the drive supports");
    const double speed = drives.commandedSpeed(w);
    FUZZ_CHECK(std::isfinite(speed) && std::abs(speed) <= max_speed * (1 + 1e-12),
               "a commanded speed within the 32-bit target's range");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  fuzz::UdpPeer master;
  can::UdpCanSettings transport_settings;
  transport_settings.peer_port = master.port();
  can::UdpCanTransport transport(transport_settings);
  sim::IdealWheels wheels;
  const sim::Cia402Settings settings;
  sim::Cia402Drives drives(transport, wheels, settings);
  hal::Nanoseconds now = 0;
  drives.step(now);  // power-on
  for (int records = 0; records < 256 && !in.empty(); ++records) {
    const std::size_t length = in.u8() % 48;
    const int steps = 1 + in.u8() % 32;
    const can::UdpCanCounters before = transport.counters();
    const std::uint64_t accounted = fuzz::accountedDatagrams(transport);
    master.send(in.bytes(length), net::localPort(transport.fd()));
    fuzz::awaitDatagram(transport.fd());
    for (int i = 0; i < steps; ++i) {
      now += hal::kMillisecond;
      {
        fuzz::NoAllocation guard("Cia402Drives::step");
        drives.step(now);
      }
      checkDrives(drives, settings);
    }
    const can::UdpCanCounters& after = transport.counters();
    FUZZ_CHECK(after.datagrams == before.datagrams + 1, "the transport read the datagram once");
    FUZZ_CHECK(fuzz::accountedDatagrams(transport) == accounted + 1, "and accounted for it once");
    FUZZ_CHECK(after.refused == 0 && after.send_errors == 0, "the drives send only what the wire carries");
    master.drain([](std::span<const std::uint8_t> bytes) {
      can::Frame f;
      FUZZ_CHECK(udpcan::decode(bytes, f) == udpcan::DropReason::kNone && can::isStandardDataFrame(f),
                 "every frame the drives send decodes back to a CAN 2.0A data frame");
    });
  }
  return 0;
}
