#pragma once
/// @file fuzz_support.h
/// What the harnesses of tests/fuzz share: the check that aborts (so that libFuzzer and
/// corpus_runner.cpp both fail), a reader of the fuzzer's bytes, the allocation guard of the
/// per-tick path, the loaders' error contract, the CRC fix-up that lets mutated frames reach the
/// value checks, and a UDP peer on 127.0.0.1. With TELELOCO_FUZZ_TELEOP_RIGS defined before the
/// include: the robot and the station over fake devices and the real UDP link, ticked on a fake
/// clock, each tick's outputs checked against their limits (the harnesses whose decoder feeds a
/// controller).
///
/// The allocation guard counts through the sanitizers' malloc hooks: in the fuzz build and the
/// sanitize build it fails a harness whose guarded call allocates; a build without a sanitizer
/// has no hooks and checks nothing there.

#include <sys/socket.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <optional>
#include <span>
#include <string>
#include <type_traits>

#include "hal/linux/arm_wire.h"
#include "hal/linux/socket.h"
#include "hal/linux/udp_can.h"
#include "hal/linux/wire_bytes.h"
#include "tests/support/source_dir.h"

extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*))
    __attribute__((weak));

namespace teleloco::fuzz {

[[noreturn]] inline void failed(const char* file, int line, const char* condition, const char* what) {
  std::fprintf(stderr, "%s:%d: fuzz check failed: %s (%s)\n", file, line, what, condition);
  std::fflush(stderr);
  std::abort();
}

/// A failed check aborts: libFuzzer keeps the input as a crash, corpus_runner's test fails.
#define FUZZ_CHECK(condition, what)                                                  \
  do {                                                                               \
    if (!(condition)) ::teleloco::fuzz::failed(__FILE__, __LINE__, #condition, what); \
  } while (false)

/// The fuzzer's bytes, taken from the front; past the end every read gives zeros.
class Input {
 public:
  Input(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool empty() const { return at_ == size_; }
  std::size_t remaining() const { return size_ - at_; }
  std::uint8_t u8() { return empty() ? 0 : data_[at_++]; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(u8() | (u8() << 8)); }
  std::uint32_t u32() { return u16() | (std::uint32_t{u16()} << 16); }
  std::uint64_t u64() { return u32() | (std::uint64_t{u32()} << 32); }
  double f64() {
    const std::uint64_t bits = u64();
    double value;
    std::memcpy(&value, &bits, sizeof value);
    return value;
  }
  /// Up to n bytes (fewer at the end).
  std::span<const std::uint8_t> bytes(std::size_t n) {
    const std::size_t taken = std::min(n, remaining());
    const std::span<const std::uint8_t> out(data_ + at_, taken);
    at_ += taken;
    return out;
  }
  std::span<const std::uint8_t> rest() { return bytes(remaining()); }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
};

// ------------------------------------------------------------------ no allocation per tick

inline thread_local bool tl_counting = false;
inline thread_local std::uint64_t tl_allocations = 0;

inline void countAllocation(const volatile void*, std::size_t) {
  if (tl_counting) ++tl_allocations;
}
inline void ignoreFree(const volatile void*) {}

/// Fails, naming `what`, if anything on this thread allocates while it lives (see the file's
/// head for the builds that can tell).
class NoAllocation {
 public:
  explicit NoAllocation(const char* what) : what_(what) {
    static const bool hooked = __sanitizer_install_malloc_and_free_hooks != nullptr &&
                               __sanitizer_install_malloc_and_free_hooks(&countAllocation, &ignoreFree) != 0;
    (void)hooked;
    tl_allocations = 0;
    tl_counting = true;
  }
  ~NoAllocation() {
    tl_counting = false;
    if (tl_allocations != 0) failed(__FILE__, __LINE__, "allocations == 0", what_);
  }
  NoAllocation(const NoAllocation&) = delete;
  NoAllocation& operator=(const NoAllocation&) = delete;

 private:
  const char* what_;
};

// ------------------------------------------------------------------ loaders

/// Runs a start-up loader: its result, or nullopt if it refused the input with an exception of
/// the standard hierarchy whose message says why — non-empty, and naming `source` (the file as
/// the loader was told to name it in messages). Anything else escapes and is a crash.
template <class Load>
auto loadOrRefuse(Load&& load, const std::string& source) -> std::optional<decltype(load())> {
  try {
    return load();
  } catch (const std::exception& e) {
    const std::string what = e.what() != nullptr ? e.what() : "";
    if (what.empty() || what.find(source) == std::string::npos) {
      std::fprintf(stderr, "refused with: '%s'\n", what.c_str());
      failed(__FILE__, __LINE__, "the message names the source", "a refused input's message says why");
    }
    return std::nullopt;
  }
}

/// The fuzzer's bytes as text.
inline std::string text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

inline std::string sourcePath(const std::string& relative) {
  return std::string(teleloco::test::sourceDir()) + "/" + relative;
}

// ------------------------------------------------------------------ framed messages

/// Up to one datagram of the fuzzer's bytes, in a buffer of its own.
struct Datagram {
  std::array<std::uint8_t, 512> bytes{};
  std::size_t size = 0;
  std::span<const std::uint8_t> view() const { return {bytes.data(), size}; }
};

/// One record of a datagram stream: a control byte (bit 0: fix the CRC up, bit 1: send nothing
/// this tick, bits 2–3: a pause before the tick), a size (two bytes, little-endian, at most the
/// buffer's 512: an arm state is 259) and that many bytes. The CRC
/// fix-up writes the CRC-32 of a framed message (docs/protocols.md §1.1) over its last four
/// bytes, so that mutations reach the header's and the values' checks; on the link, whose
/// datagrams are authenticated, the rig makes it its own peer's instead (LinkRig::seal).
struct Record {
  Datagram datagram;
  bool fix = false;
  bool send = true;
  int pause_ms = 0;  ///< 0, 1, 30 or 300: inside T1, past T1, past T2
};

inline void fixCrc(Datagram& d) {
  if (d.size < 10) return;
  wire::putU32(d.bytes, d.size - 4, wire::crc32(std::span<const std::uint8_t>(d.bytes.data(), d.size - 4)));
}

inline Record readRecord(Input& in) {
  Record r;
  const std::uint8_t control = in.u8();
  const std::span<const std::uint8_t> body = in.bytes(std::min<std::size_t>(in.u16(), r.datagram.bytes.size()));
  std::copy(body.begin(), body.end(), r.datagram.bytes.begin());
  r.datagram.size = body.size();
  r.fix = (control & 1u) != 0;
  if (r.fix) fixCrc(r.datagram);
  r.send = (control & 2u) == 0;
  static constexpr std::array<int, 4> kPauses{0, 1, 30, 300};
  r.pause_ms = kPauses[(control >> 2) & 3u];
  return r;
}

/// One per-tick decoder's contract on one input: a single verdict, kNone or one drop reason
/// (`Reason::kCount` is none); the output written only on kNone; an accepted message re-encodes to
/// the very bytes it came from (every field is kept); no allocation. Returns the verdict.
template <class Message, class Decode, class Encode>
auto checkDecoder(std::span<const std::uint8_t> in, Message& out, Decode&& decode, Encode&& encode) {
  static_assert(std::is_trivially_copyable_v<Message>);
  using Reason = decltype(decode(in, out));
  std::array<unsigned char, sizeof(Message)> before{};
  std::memcpy(before.data(), &out, sizeof out);
  Reason reason;
  {
    NoAllocation guard("a decoder");
    reason = decode(in, out);
  }
  FUZZ_CHECK(static_cast<std::size_t>(reason) < static_cast<std::size_t>(Reason::kCount), "a known verdict");
  if (reason != Reason::kNone) {
    FUZZ_CHECK(std::memcmp(before.data(), &out, sizeof out) == 0, "a dropped message leaves the output untouched");
    return reason;
  }
  std::array<std::uint8_t, 512> again{};
  const std::size_t size = encode(out, std::span<std::uint8_t>(again));
  FUZZ_CHECK(size == in.size() && std::equal(in.begin(), in.end(), again.begin()),
             "an accepted message re-encodes to its bytes");
  return reason;
}

/// The arm protocol's TCP reader reads a header, then the rest (armwire::lengthFromHeader): its
/// verdict on the header of `in` must be the whole frame's (`frame`, the decoder's).
inline void checkArmHeader(std::span<const std::uint8_t> in, armwire::Kind kind, bool any_version,
                           armwire::DropReason frame) {
  if (in.size() < armwire::kHeaderSize) return;
  armwire::DropReason header = armwire::DropReason::kNone;
  const std::size_t size = armwire::lengthFromHeader(in.first(armwire::kHeaderSize), kind, any_version, header);
  FUZZ_CHECK((size == 0) == (header != armwire::DropReason::kNone), "a length exactly when the header is good");
  if (header != armwire::DropReason::kNone) FUZZ_CHECK(frame == header, "the header's reason is the frame's");
  if (frame == armwire::DropReason::kNone) FUZZ_CHECK(size == in.size(), "an accepted frame has the header's length");
}

/// The datagrams a CAN-over-UDP transport has accounted for: each read one is received, skipped,
/// foreign, dropped by reason or an error frame — exactly one of them.
inline std::uint64_t accountedDatagrams(const can::UdpCanTransport& t) {
  const can::UdpCanCounters& c = t.counters();
  return c.received + c.skipped + c.foreign + c.dropped.total() + t.status().error_frames;
}

// ------------------------------------------------------------------ a UDP peer

/// A UDP socket on 127.0.0.1 (an ephemeral port) playing the other end of a transport.
class UdpPeer {
 public:
  UdpPeer() : fd_(net::openUdp(net::endpoint("127.0.0.1", 0))) {}
  std::uint16_t port() const { return net::localPort(fd_.get()); }
  int fd() const { return fd_.get(); }
  void send(std::span<const std::uint8_t> bytes, std::uint16_t to_port) const {
    // A datagram the kernel refuses (too long for nothing: ours are ≤ 512 bytes) is a harness bug.
    FUZZ_CHECK(net::sendDatagram(fd_.get(), bytes, net::endpoint("127.0.0.1", to_port)) == 0,
               "the peer's datagram was sent");
  }
  /// Every datagram pending now (none waited for), each handed to on(bytes).
  template <class On>
  void drain(On&& on) {
    for (int i = 0; i < 4096; ++i) {
      const long n = net::receiveDatagram(fd_.get(), buffer_);
      if (n < 0) return;
      on(std::span<const std::uint8_t>(buffer_.data(), std::min(static_cast<std::size_t>(n), buffer_.size())));
    }
  }

 private:
  net::FileDescriptor fd_;
  std::array<std::uint8_t, 1024> buffer_{};
};

/// How long a datagram sent on 127.0.0.1 may take to arrive: the harnesses wait for it before
/// the tick that reads it, so that a run does not depend on the scheduler.
inline constexpr hal::Nanoseconds kArrival = 2 * hal::kSecond;

inline void awaitDatagram(int fd) {
  FUZZ_CHECK(net::waitReadable(fd, kArrival), "a datagram sent on 127.0.0.1 arrived");
}

}  // namespace teleloco::fuzz

#ifdef TELELOCO_FUZZ_TELEOP_RIGS

#include <cmath>
#include <filesystem>
#include <memory>

#include "control/model/dynamics.h"
#include "control/model/kinematics.h"
#include "control/model/urdf_loader.h"
#include "firmware/executive/executive.h"
#include "firmware/teleop/robot_system.h"
#include "firmware/teleop/station_system.h"
#include "hal/linux/link_wire.h"
#include "hal/linux/realtime_clock.h"
#include "hal/linux/udp_link.h"
#include "sim_hal/devices/loopback_link.h"
#include "tests/firmware/fake_devices.h"
#include "tests/support/link_peer.h"
#include "tests/support/panda.h"

namespace teleloco::fuzz {

/// The model a loaded configuration names: the project's Panda (the one URDF of the tree, loaded
/// once) or, for any other file, that file's.
inline Model modelAt(const std::string& urdf) {
  std::error_code error;
  if (std::filesystem::equivalent(urdf, test::pandaUrdfPath(), error)) return test::pandaModel();
  return loadUrdfModel(urdf);
}

/// The large telemetry ring a RobotSystem writes to, one for every input.
inline exec::TelemetryRing& telemetryRing() {
  static const auto shared = std::make_unique<exec::TelemetryRing>();
  return *shared;
}

/// The arms' configuration at start-up (the one of the teleoperation tests).
inline VecN restingPosture() { return (VecN() << 0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785).finished(); }

/// An arm at rest at q, its measured torque gravity's.
inline void restArm(test::FakeArm& arm, const Model& model, const VecN& q) {
  Data data;
  forwardKinematics(model, data, q);
  computeGravity(model, data);
  for (std::size_t i = 0; i < hal::kArmJoints; ++i) {
    arm.state.q[i] = q(Eigen::Index(i));
    arm.state.tau_measured[i] = data.g(Eigen::Index(i));
  }
}

template <std::size_t N>
bool allFinite(const std::array<double, N>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

/// Every joint torque finite and within ±τmax.
inline bool withinEffort(const hal::JointArray& tau, const VecN& tau_max) {
  for (std::size_t i = 0; i < tau.size(); ++i) {
    if (!std::isfinite(tau[i]) || std::abs(tau[i]) > tau_max(Eigen::Index(i))) return false;
  }
  return true;
}

inline hal::UdpLinkSettings loopbackLink(const char* name, std::uint16_t peer_port) {
  hal::UdpLinkSettings s;
  s.name = name;
  s.local_address = "127.0.0.1";
  s.peer_address = "127.0.0.1";
  s.peer_port = peer_port;
  s.key = test::testLinkKey();
  return s;
}

/// A rig's far end of the link (test::LinkPeer on a UdpPeer): hears every datagram the rig's end
/// sends (each must be one it accepts), and makes a fuzzer's datagram of its kind its own — its
/// session, naming and echoing what it heard (so it binds, §4.7), tagged and sealed — leaving the
/// fuzzer the id, the times and the payload.
template <class Heard>
class LinkRigPeer {
 public:
  std::uint16_t port() const { return socket_.port(); }
  void send(std::span<const std::uint8_t> bytes, std::uint16_t to_port) const { socket_.send(bytes, to_port); }
  template <class Message>
  void sendMessage(Message m, std::uint16_t to_port, hal::Nanoseconds now) {
    const std::uint64_t id = m.stamps.id;
    m.stamps = peer_.next(now);
    m.stamps.id = id;
    std::array<std::uint8_t, linkwire::kMaxMessageSize> bytes{};
    send(std::span<const std::uint8_t>(bytes.data(), peer_.encode(m, bytes)), to_port);
  }
  void hearAll(hal::Nanoseconds now, const char* what) {
    socket_.drain([&](std::span<const std::uint8_t> bytes) {
      Heard heard;
      FUZZ_CHECK(peer_.hear(bytes, heard, now) == wire::DropReason::kNone, what);
    });
  }
  void seal(Datagram& d, linkwire::Kind kind, std::size_t size, hal::Nanoseconds now) {
    if (d.size != size) return;
    const linkwire::Stamps s = peer_.next(now);
    wire::putU64(d.bytes, 6, s.sender_session);
    wire::putU64(d.bytes, 14, s.receiver_session);
    wire::putU64(d.bytes, 38, s.echo);
    wire::putI64(d.bytes, 46, s.echo_sent);
    (void)linkwire::seal(std::span<std::uint8_t>(d.bytes.data(), d.size), kind, peer_.key());
  }
  const linkwire::Key& key() const { return peer_.key(); }

 private:
  UdpPeer socket_;
  test::LinkPeer peer_;
};

/// The robot (RobotSystem) over a fake follower arm and base and the real UDP link, the harness
/// its station. Each tick's outputs are checked: follower torque within ±τmax, wheel speeds
/// within the base's limit, every status it sends one the station accepts.
class RobotRig {
 public:
  using Received = linkwire::CommandMessage;
  explicit RobotRig(const exec::RobotSettings& settings = {})
      : settings_(settings),
        follower_(clock_),
        base_(clock_),
        link_(loopbackLink("robot link", station_.port()), clock_),
        robot_(test::pandaModel(), settings_, {follower_, base_, link_}, telemetryRing()),
        executive_(clock_, robot_, exec::RobotSystem::frameTable(), hal::kMillisecond, &hal::monotonicNow) {
    restArm(follower_, test::pandaModel(), restingPosture());
    robot_.start();
  }

  /// The follower's next state (the fake arm stamps and numbers it).
  hal::ArmState& followerState() { return follower_.state; }
  std::uint16_t linkPort() const { return link_.localPort(); }

  /// A datagram to the robot's link, there before the next tick.
  void send(std::span<const std::uint8_t> datagram) {
    station_.send(datagram, link_.localPort());
    pending_ = true;
  }
  /// A valid command from the station: manipulation, engaged, a small offset from the anchor.
  void sendCommand(std::uint64_t id) {
    linkwire::CommandMessage m;
    m.stamps.id = id;
    m.payload.control_mode = 1;
    m.payload.flags = hal::kLinkFlagEngage;
    m.payload.epoch = 1;
    m.payload.offset_position = {0.01, 0.0, -0.01};
    station_.sendMessage(m, link_.localPort(), clock_.now());
    pending_ = true;
  }
  /// A fuzzer's datagram made the station's own (LinkRigPeer::seal).
  void seal(Datagram& d) { station_.seal(d, linkwire::Kind::kCommand, linkwire::kCommandSize, clock_.now()); }
  const linkwire::Key& key() const { return station_.key(); }

  /// One tick after pause_ms more of silence, its outputs checked.
  void tick(int pause_ms = 0) {
    if (pending_) FUZZ_CHECK(link_.waitReadable(kArrival), "a datagram sent on 127.0.0.1 arrived");
    pending_ = false;
    clock_.now_ += pause_ms * hal::kMillisecond;
    {
      NoAllocation guard("the robot's tick");
      executive_.tick();
    }
    clock_.now_ += hal::kMillisecond;
    exec::TelemetryRecord record;
    while (telemetryRing().pop(record)) {
    }
    check();
  }

  const exec::RobotSystem& robot() const { return robot_; }
  const hal::UdpRobotLink& link() const { return link_; }

 private:
  void check() {
    const Model& model = test::pandaModel();
    FUZZ_CHECK(follower_.writes > 0, "the robot commands its follower arm every tick");
    FUZZ_CHECK(withinEffort(follower_.command.tau, model.tau_max), "follower torque finite, within ±τmax");
    for (double w : base_.command.wheel_velocity) {
      FUZZ_CHECK(std::isfinite(w) && std::abs(w) <= settings_.base_limits.wheel_speed_max * (1 + 1e-9),
                 "wheel speeds finite, within the base's limit");
    }
    station_.hearAll(clock_.now(), "every status the robot sends is one the station accepts");
  }

  exec::RobotSettings settings_;
  test::FakeClock clock_;
  test::FakeArm follower_;
  test::FakeBase base_;
  LinkRigPeer<linkwire::StatusMessage> station_;
  hal::UdpRobotLink link_;
  exec::RobotSystem robot_;
  exec::Executive<exec::RobotSystem, exec::RobotSystem::kTasks> executive_;
  bool pending_ = false;
};

/// The operator's station (StationSystem) over a fake mouse, keyboard and leader arm and the real
/// UDP link, the harness its robot. Each tick's outputs are checked: leader torque within ±τmax,
/// every command it sends one the robot accepts, the base twist within the mouse mapping's.
class StationRig {
 public:
  using Received = linkwire::StatusMessage;
  explicit StationRig(exec::OperatorInterface interface)
      : leader_(clock_),
        link_(loopbackLink("station link", robot_.port()), clock_),
        station_(test::pandaModel(), settings(interface), {link_, &keys_, &mouse_, &leader_}) {
    restArm(leader_, test::pandaModel(), restingPosture());
    station_.start();
  }

  hal::MouseState& mouse() { return mouse_.state; }
  hal::KeyState& keys() { return keys_.state; }
  hal::Nanoseconds now() const { return clock_.now(); }
  const exec::StationSystem& station() const { return station_; }
  const hal::UdpStationLink& link() const { return link_; }

  /// A datagram to the station's link, there before the next tick.
  void send(std::span<const std::uint8_t> datagram) {
    robot_.send(datagram, link_.localPort());
    pending_ = true;
  }
  /// A valid status from the robot: live, confirming the station's epoch.
  void sendStatus(std::uint64_t id) {
    linkwire::StatusMessage m;
    m.stamps.id = id;
    m.payload.epoch = station_.epoch();
    m.payload.robot_state = hal::LinkState::kLive;
    robot_.sendMessage(m, link_.localPort(), clock_.now());
    pending_ = true;
  }
  /// A fuzzer's datagram made the robot's own (LinkRigPeer::seal).
  void seal(Datagram& d) { robot_.seal(d, linkwire::Kind::kStatus, linkwire::kStatusSize, clock_.now()); }
  const linkwire::Key& key() const { return robot_.key(); }

  /// One tick after pause_ms more of silence, its outputs checked.
  void tick(int pause_ms = 0) {
    if (pending_) FUZZ_CHECK(link_.waitReadable(kArrival), "a datagram sent on 127.0.0.1 arrived");
    pending_ = false;
    clock_.now_ += pause_ms * hal::kMillisecond;
    {
      NoAllocation guard("the station's tick");
      executive_.tick();
    }
    clock_.now_ += hal::kMillisecond;
    check();
  }

 private:
  static exec::StationSettings settings(exec::OperatorInterface interface) {
    exec::StationSettings s;
    s.interface = interface;
    Data data;
    forwardKinematics(test::pandaModel(), data, restingPosture());
    s.pivot.pose = data.oMtip;
    return s;
  }

  void check() {
    FUZZ_CHECK(withinEffort(leader_.command.tau, test::pandaModel().tau_max), "leader torque finite, within ±τmax");
    const hal::LinkCommand& c = station_.lastCommand();
    FUZZ_CHECK(linkwire::check(c) == wire::DropReason::kNone, "the station's command is one the robot accepts");
    const MouseMappingSettings mapping{};
    for (std::size_t i = 0; i < c.base_twist.size(); ++i) {
      FUZZ_CHECK(std::abs(c.base_twist[i]) <= mapping.base_max(Eigen::Index(i)) * (1 + 1e-9),
                 "the base twist within the mouse mapping's maximum");
    }
    robot_.hearAll(clock_.now(), "every command the station sends is one the robot accepts");
  }

  test::FakeClock clock_;
  test::FakeMouse mouse_;
  test::FakeKeyboard keys_;
  test::FakeArm leader_;
  LinkRigPeer<linkwire::CommandMessage> robot_;
  hal::UdpStationLink link_;
  exec::StationSystem station_;
  exec::Executive<exec::StationSystem, exec::StationSystem::kTasks> executive_{
      clock_, station_, exec::StationSystem::frameTable(), hal::kMillisecond, &hal::monotonicNow};
  bool pending_ = false;
};

/// One record through a rig's link (RobotRig or StationRig): the harness's own decode
/// (checkDecoder, and an accepted payload passing linkwire::check), then the real transport's
/// receive in the rig's tick. The two agree: the transport accepted the datagram or counted
/// exactly one drop, under the decoder's reason (a message the decoder accepts may still be
/// stale: an id not newer than the last).
template <class Rig>
void feedLink(Rig& rig, Record record) {
  if (record.fix) rig.seal(record.datagram);
  const std::span<const std::uint8_t> bytes = record.datagram.view();
  typename Rig::Received message;
  const linkwire::Key& key = rig.key();
  const wire::DropReason reason = checkDecoder(
      bytes, message, [&](auto in, auto& out) { return linkwire::decode(in, key, out); },
      [&](const auto& m, auto out) { return linkwire::encode(m, key, out); });
  if (reason == wire::DropReason::kNone) {
    FUZZ_CHECK(linkwire::check(message.payload) == wire::DropReason::kNone, "an accepted payload passes check()");
  }
  const hal::UdpLinkCounters before = rig.link().counters();
  if (record.send) rig.send(bytes);
  rig.tick(record.pause_ms);
  const hal::UdpLinkCounters& after = rig.link().counters();
  const std::uint64_t received = after.received - before.received;
  const std::uint64_t dropped = after.dropped.total() - before.dropped.total();
  if (!record.send) {
    FUZZ_CHECK(received == 0 && dropped == 0, "nothing sent, nothing received");
    return;
  }
  FUZZ_CHECK(received + dropped == 1, "the transport accepted the datagram or counted one drop");
  if (reason != wire::DropReason::kNone) {
    FUZZ_CHECK(after.dropped[reason] == before.dropped[reason] + 1, "the transport's reason is the decoder's");
  } else if (received == 0) {
    // An authentic, well-formed message is dropped only by the session's rules (§4.7).
    const auto more = [&](wire::DropReason r) { return after.dropped[r] == before.dropped[r] + 1; };
    FUZZ_CHECK(more(wire::DropReason::kStale) || more(wire::DropReason::kUnbound) ||
                   more(wire::DropReason::kBadSession),
               "a well-formed message is dropped only as stale, unbound or of a bad session");
  }
}

}  // namespace teleloco::fuzz

#endif  // TELELOCO_FUZZ_TELEOP_RIGS
