// Writes the seed corpora of the per-tick decoders' harnesses: valid inputs in each harness's
// record format (see each harness's head), every message made by the project's own encoders, so
// that the fuzzer starts past the header and CRC checks. The text corpora (URDF, YAML, JSON,
// batch lines) are the shipped files and hand-written cases; these are binary. The ctest
// FuzzSeeds.AreTheEncodersOutput regenerates them and compares with the committed files, so an
// encoder change that leaves the seeds stale fails a test.
// Usage: fuzz_make_seeds OUT_DIR   (writes OUT_DIR/<harness>/seed_<k>.bin)

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "hal/linux/arm_wire.h"
#include "hal/linux/canopen.h"
#include "hal/linux/evdev_events.h"
#include "hal/linux/link_wire.h"
#include "hal/linux/udp_can_wire.h"
#include "tests/support/link_peer.h"

namespace {

using namespace teleloco;
using Bytes = std::vector<std::uint8_t>;

struct Writer {
  std::filesystem::path root;
  void write(const std::string& harness, int k, const Bytes& bytes) const {
    const std::filesystem::path dir = root / harness;
    std::filesystem::create_directories(dir);
    char name[32];
    std::snprintf(name, sizeof name, "seed_%d.bin", k);
    std::ofstream out(dir / name, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw std::runtime_error("cannot write " + (dir / name).string());
  }
};

void u8(Bytes& b, std::uint8_t v) { b.push_back(v); }
void u16(Bytes& b, std::uint16_t v) {
  u8(b, static_cast<std::uint8_t>(v));
  u8(b, static_cast<std::uint8_t>(v >> 8));
}
void u32(Bytes& b, std::uint32_t v) {
  u16(b, static_cast<std::uint16_t>(v));
  u16(b, static_cast<std::uint16_t>(v >> 16));
}
void f64(Bytes& b, double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  u32(b, static_cast<std::uint32_t>(bits));
  u32(b, static_cast<std::uint32_t>(bits >> 32));
}

/// An encoded message, as many bytes as the encoder wrote.
template <class Message, class Encode>
Bytes encoded(const Message& m, Encode&& encode) {
  Bytes out(512);
  out.resize(encode(m, wire::Bytes(out.data(), out.size())));
  return out;
}

/// fuzz_support.h's record: control byte (bit 0: fix the CRC up — the encoders' CRC is right,
/// but a mutation of the body then still reaches the value checks), size (u16), bytes.
void record(Bytes& b, const Bytes& message, std::uint8_t control = 1) {
  u8(b, control);
  u16(b, static_cast<std::uint16_t>(message.size()));
  b.insert(b.end(), message.begin(), message.end());
}

const hal::JointArray kRest{0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785};

void armSeeds(const Writer& w) {
  auto encode = [](const auto& m, wire::Bytes out) { return armwire::encode(m, out); };
  // The controller's side: a stream of states (torque mode), the TCP replies among them.
  Bytes states;
  for (std::uint64_t id = 1; id <= 4; ++id) {
    armwire::StateMessage s;
    s.id = id;
    s.stamp = static_cast<std::int64_t>(id) * 1'000'000;
    s.q = kRest;
    s.tau_measured = {0.0, -3.0, 0.0, 20.0, 0.0, 2.0, 0.0};
    s.mode = armwire::ArmMode::kTorque;
    s.success_rate = 1.0f;
    record(states, encoded(s, encode));
  }
  w.write("arm_state", 1, states);
  Bytes replies;
  armwire::ConnectReplyMessage connect_reply;
  connect_reply.udp_port = 47101;
  record(replies, encoded(connect_reply, encode));
  record(replies, encoded(armwire::ReplyMessage{7, armwire::ReplyStatus::kDone}, encode));
  armwire::StateMessage reflex;
  reflex.id = 9;
  reflex.q = kRest;
  reflex.mode = armwire::ArmMode::kReflex;
  reflex.errors = armwire::kErrorCommunication;
  record(replies, encoded(reflex, encode), 1 | (2 << 2));  // after 30 ms of silence
  w.write("arm_state", 2, replies);

  // The arm's side: commands, and the TCP connect and requests.
  Bytes commands;
  for (std::uint64_t id = 1; id <= 3; ++id) {
    armwire::CommandMessage c;
    c.echo = id;
    c.tau = {0.0, -3.0, 0.0, 20.0, 0.0, 2.0, 0.0};
    record(commands, encoded(c, encode));
  }
  armwire::CommandMessage finished;
  finished.echo = 4;
  finished.flags = armwire::kFlagFinished;
  record(commands, encoded(finished, encode));
  w.write("arm_command", 1, commands);
  Bytes tcp;
  record(tcp, encoded(armwire::ConnectMessage{armwire::kVersion, 47102}, encode));
  record(tcp, encoded(armwire::RequestMessage{1, armwire::RequestKind::kStartTorque}, encode));
  record(tcp, encoded(armwire::RequestMessage{2, armwire::RequestKind::kResetReflex}, encode));
  w.write("arm_command", 2, tcp);
  w.write("arm_tcp", 1, tcp);  // the same stream, written to the arm's TCP connection
}

void linkSeeds(const Writer& w) {
  // The rigs make each record their own peer's (its session, echo and tag: fuzz_support.h's
  // LinkRigPeer::seal); these carry the test key's tags and a session of their own.
  auto encode = [](const auto& m, wire::Bytes out) { return linkwire::encode(m, test::testLinkKey(), out); };
  constexpr std::uint64_t kSession = 0x5EED;
  // Station → robot: manipulation, engaged, moving; then locomotion driving the base.
  Bytes commands;
  for (std::uint64_t id = 1; id <= 4; ++id) {
    linkwire::CommandMessage m;
    m.stamps = {kSession, 0, id, static_cast<hal::Nanoseconds>(id) * 1'000'000, id - 1, 0, 0};
    m.payload.control_mode = 1;
    m.payload.flags = hal::kLinkFlagEngage;
    m.payload.epoch = 1;
    m.payload.offset_position = {0.002 * static_cast<double>(id), 0.0, -0.001};
    m.payload.twist = {0.02, 0.0, 0.0, 0.0, 0.0, 0.0};
    record(commands, encoded(m, encode));
  }
  w.write("link_command", 1, commands);
  Bytes locomotion;
  for (std::uint64_t id = 1; id <= 3; ++id) {
    linkwire::CommandMessage m;
    m.stamps = {kSession, 0, id, static_cast<hal::Nanoseconds>(id) * 1'000'000, 0, 0, 0};
    m.payload.control_mode = 0;
    m.payload.flags = hal::kLinkFlagEngage;
    m.payload.base_twist = {0.1, -0.05, 0.2};
    record(locomotion, encoded(m, encode), id == 3 ? 1 | (3 << 2) : 1);  // a 300 ms gap last
  }
  w.write("link_command", 2, locomotion);

  // Robot → station: the follower's pose and the robot's view.
  Bytes statuses;
  for (std::uint64_t id = 1; id <= 4; ++id) {
    linkwire::StatusMessage m;
    m.stamps = {kSession, 0, id, static_cast<hal::Nanoseconds>(id) * 1'000'000, id, 0, 200'000};
    m.payload.tip_position = {0.45, 0.0, 0.5};
    m.payload.tip_quaternion = {0.0, 1.0, 0.0, 0.0};
    m.payload.control_mode = 1;
    m.payload.epoch = 1;
    m.payload.base_twist = {0.0, 0.0, 0.01};
    record(statuses, encoded(m, encode));
  }
  w.write("link_status", 1, statuses);
}

/// The CAN frames of a CiA 402 bus, controller's and drives' alike.
std::vector<can::Frame> busFrames() {
  namespace co = canopen;
  std::vector<can::Frame> frames{
      co::nmt(co::NmtCommand::kStart, 0),
      co::sync(),
      co::heartbeat(1, co::NmtState::kOperational),
      co::heartbeat(2, co::NmtState::kBootUp),
      co::sdoRequest(1, co::Sdo{co::SdoKind::kUploadRequest, 0x6041, 0, 0, 4}),
      co::sdoRequest(2, co::Sdo{co::SdoKind::kDownloadRequest, co::od::kModesOfOperation, 0,
                                static_cast<std::uint8_t>(co::kModeCyclicSynchronousVelocity), 1}),
      co::sdoResponse(1, co::Sdo{co::SdoKind::kUploadResponse, 0x6041, 0, 0x0237, 2}),
      co::sdoResponse(3, co::Sdo{co::SdoKind::kAbort, 0x1017, 0, co::sdo::kNoObject, 4}),
      co::rpdo1(1, co::controlword::kEnableOperation, 12000),
      co::rpdo1(4, co::controlword::kQuickStop, 0),
      co::tpdo1(2, 0x0237, -8000),
      co::tpdo2(3, 123456),
      co::emcy(4, 0x7300, 0x01),
  };
  can::Frame error;  // an error frame: bus off (SocketCAN's CAN_ERR_BUSOFF class)
  error.id = can::kErrorFlag | 0x40u;
  error.dlc = 8;
  frames.push_back(error);
  can::Frame extended;
  extended.id = can::kExtendedFlag | 0x18FF0001u;
  extended.dlc = 2;
  frames.push_back(extended);
  can::Frame remote;
  remote.id = can::kRemoteFlag | 0x181u;
  frames.push_back(remote);
  return frames;
}

Bytes datagramOf(const can::Frame& f) {
  return encoded(f, [](const can::Frame& frame, wire::Bytes out) { return udpcan::encode(frame, out); });
}

void canSeeds(const Writer& w) {
  // udp_can: a size byte (mod 48), the datagram.
  Bytes udp;
  for (const can::Frame& f : busFrames()) {
    const Bytes d = datagramOf(f);
    u8(udp, static_cast<std::uint8_t>(d.size()));
    udp.insert(udp.end(), d.begin(), d.end());
  }
  w.write("udp_can", 1, udp);

  // cia402_drives: a size byte, a step byte (1 + n ms), the datagram: the master's bring-up.
  namespace co = canopen;
  const std::vector<can::Frame> bring_up{
      co::nmt(co::NmtCommand::kEnterPreOperational, 0),
      co::sdoRequest(1, co::Sdo{co::SdoKind::kDownloadRequest, co::od::kModesOfOperation, 0,
                                static_cast<std::uint8_t>(co::kModeCyclicSynchronousVelocity), 1}),
      co::sdoRequest(1, co::Sdo{co::SdoKind::kUploadRequest, co::od::kModesOfOperationDisplay, 0, 0, 4}),
      co::nmt(co::NmtCommand::kStart, 0),
      co::rpdo1(1, co::controlword::kShutdown, 0),
      co::sync(),
      co::rpdo1(1, co::controlword::kSwitchOn, 0),
      co::sync(),
      co::rpdo1(1, co::controlword::kEnableOperation, 5000),
      co::sync(),
      co::rpdo1(1, co::controlword::kQuickStop, 0),
      co::sync(),
  };
  Bytes drives;
  for (const can::Frame& f : bring_up) {
    const Bytes d = datagramOf(f);
    u8(drives, static_cast<std::uint8_t>(d.size()));
    u8(drives, 1);  // 2 ms
    drives.insert(drives.end(), d.begin(), d.end());
  }
  w.write("cia402_drives", 1, drives);

  // cia402_master: a first byte (0: inject after the bring-up), then records: tag 1 + four
  // wheel speeds (a cycle), tag 0 + a frame (id u16, DLC, 8 data bytes), tag 2 bus state,
  // tag 3 a pause (ms), tag 4 recover().
  auto cycle = [](Bytes& b, double speed) {
    u8(b, 1);
    for (int i = 0; i < 4; ++i) f64(b, i % 2 == 0 ? speed : -speed);
  };
  auto inject = [](Bytes& b, const can::Frame& f) {
    u8(b, 0);
    u16(b, static_cast<std::uint16_t>(f.id));
    u8(b, f.dlc);
    b.insert(b.end(), f.data.begin(), f.data.end());
  };
  Bytes master;
  u8(master, 0);
  for (int i = 0; i < 4; ++i) cycle(master, 2.0);
  inject(master, co::emcy(2, 0x2310, 0x03));  // over-current on drive 2
  cycle(master, 2.0);
  cycle(master, 0.0);
  u8(master, 4);                              // recover
  for (int i = 0; i < 3; ++i) cycle(master, 1.0);
  u8(master, 2);
  u8(master, 1);                              // bus off
  cycle(master, 1.0);
  w.write("cia402_master", 1, master);
  Bytes stale;
  u8(stale, 0);
  cycle(stale, 3.0);
  u8(stale, 3);
  u8(stale, 200);                             // 200 ms without a cycle: heartbeats lapse
  cycle(stale, 3.0);
  inject(stale, co::heartbeat(3, co::NmtState::kPreOperational));
  cycle(stale, 3.0);
  w.write("cia402_master", 2, stale);
}

void evdevSeeds(const Writer& w) {
  // A first byte (bit 0: absolute axes, then six ranges), then events of 8 bytes: a delay in
  // 0.5 ms, type, code (u16), value (i32).
  auto event = [](Bytes& b, std::uint8_t delay, std::uint16_t type, std::uint16_t code, std::int32_t value) {
    u8(b, delay);
    u8(b, static_cast<std::uint8_t>(type));
    u16(b, code);
    u32(b, static_cast<std::uint32_t>(value));
  };
  Bytes relative;
  u8(relative, 0);
  event(relative, 0, evdev::kEvKey, evdev::kKeyM, 1);  // manipulation
  event(relative, 0, evdev::kEvSyn, evdev::kSynReport, 0);
  event(relative, 2, evdev::kEvKey, evdev::kKeyM, 0);
  event(relative, 0, evdev::kEvSyn, evdev::kSynReport, 0);
  for (int i = 0; i < 8; ++i) {
    event(relative, 16, evdev::kEvRel, 0, 120);  // REL_X
    event(relative, 0, evdev::kEvRel, 2, -40);   // REL_Z
    event(relative, 0, evdev::kEvSyn, evdev::kSynReport, 0);
  }
  event(relative, 4, evdev::kEvKey, evdev::kBtn0, 1);
  event(relative, 0, evdev::kEvSyn, evdev::kSynReport, 0);
  event(relative, 4, evdev::kEvSyn, evdev::kSynDropped, 0);
  event(relative, 0, evdev::kEvKey, evdev::kKeySpace, 1);
  event(relative, 0, evdev::kEvSyn, evdev::kSynReport, 0);
  w.write("evdev", 1, relative);

  Bytes absolute;
  u8(absolute, 1);
  for (int axis = 0; axis < 6; ++axis) {
    u32(absolute, static_cast<std::uint32_t>(-350));
    u32(absolute, 350);
  }
  event(absolute, 0, evdev::kEvKey, evdev::kKeyL, 1);  // locomotion
  event(absolute, 0, evdev::kEvSyn, evdev::kSynReport, 0);
  for (int i = 0; i < 6; ++i) {
    event(absolute, 16, evdev::kEvAbs, static_cast<std::uint16_t>(i), 200);
    event(absolute, 0, evdev::kEvSyn, evdev::kSynReport, 0);
  }
  event(absolute, 16, evdev::kEvAbs, 5, 0);
  event(absolute, 0, evdev::kEvSyn, evdev::kSynReport, 0);
  w.write("evdev", 2, absolute);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds OUT_DIR\n");
    return 2;
  }
  try {
    const Writer w{argv[1]};
    armSeeds(w);
    linkSeeds(w);
    canSeeds(w);
    evdevSeeds(w);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_make_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
