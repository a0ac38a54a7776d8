#include "hal/linux/link_wire.h"

#include <array>
#include <cassert>
#include <cmath>

namespace teleloco::linkwire {
namespace {

using wire::Bytes;
using wire::ConstBytes;
using wire::DropReason;

constexpr std::uint8_t kLastMode = 1;  // control mode and motion mode: 0 or 1

constexpr wire::FrameSpec kCommandFrame{static_cast<std::uint8_t>(Kind::kCommand), kCommandSize, kVersion};
constexpr wire::FrameSpec kStatusFrame{static_cast<std::uint8_t>(Kind::kStatus), kStatusSize, kVersion};

template <std::size_t N>
void putF64s(Bytes out, std::size_t at, const std::array<double, N>& values) {
  for (std::size_t i = 0; i < N; ++i) wire::putF64(out, at + 8 * i, values[i]);
}

template <std::size_t N>
void getF64s(ConstBytes in, std::size_t at, std::array<double, N>& values) {
  for (std::size_t i = 0; i < N; ++i) values[i] = wire::getF64(in, at + 8 * i);
}

template <std::size_t N>
bool finite(const std::array<double, N>& values) {
  for (const double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

bool unit(const std::array<double, 4>& q) {
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  return std::abs(norm - 1.0) <= kQuaternionNormTolerance;
}

bool knownState(hal::LinkState state) { return static_cast<std::uint8_t>(state) < hal::kLinkStateCount; }

// ---- The stamps: id 6, sent 14, echo 22, echo_sent 30, hold 38 (both kinds).

void putStamps(Bytes out, const Stamps& s) {
  wire::putU64(out, 6, s.id);
  wire::putI64(out, 14, s.sent);
  wire::putU64(out, 22, s.echo);
  wire::putI64(out, 30, s.echo_sent);
  wire::putI64(out, 38, s.hold);
}

Stamps getStamps(ConstBytes in) {
  return {wire::getU64(in, 6), wire::getI64(in, 14), wire::getU64(in, 22), wire::getI64(in, 30),
          wire::getI64(in, 38)};
}

}  // namespace

DropReason check(const hal::LinkCommand& p) {
  if (!finite(p.offset_position) || !finite(p.offset_quaternion) || !finite(p.twist) || !finite(p.base_twist)) {
    return DropReason::kNonFinite;
  }
  if (p.control_mode > kLastMode || p.motion_mode > kLastMode ||
      static_cast<std::uint8_t>(p.interface) > static_cast<std::uint8_t>(hal::LinkInterface::kArm) ||
      (p.flags & ~hal::kLinkCommandFlagsKnown) != 0 || !knownState(p.station_state) ||
      !unit(p.offset_quaternion)) {
    return DropReason::kBadValue;
  }
  return DropReason::kNone;
}

DropReason check(const hal::LinkStatus& p) {
  if (!finite(p.tip_position) || !finite(p.tip_quaternion) || !finite(p.base_twist)) {
    return DropReason::kNonFinite;
  }
  if (p.control_mode > kLastMode || p.motion_mode > kLastMode || !knownState(p.robot_state) ||
      !unit(p.tip_quaternion)) {
    return DropReason::kBadValue;
  }
  return DropReason::kNone;
}

// ---- Command: modes 46, 47, interface 48, flags 49, epoch 50, offset position 54, offset
// quaternion 78, twist 110, base twist 158, station state 182, crc 183.

std::size_t encode(const CommandMessage& m, Bytes out) {
  assert(out.size() >= kCommandSize);
  const hal::LinkCommand& p = m.payload;
  putStamps(out, m.stamps);
  wire::putU8(out, 46, p.control_mode);
  wire::putU8(out, 47, p.motion_mode);
  wire::putU8(out, 48, static_cast<std::uint8_t>(p.interface));
  wire::putU8(out, 49, p.flags);
  wire::putU32(out, 50, p.epoch);
  putF64s(out, 54, p.offset_position);
  putF64s(out, 78, p.offset_quaternion);
  putF64s(out, 110, p.twist);
  putF64s(out, 158, p.base_twist);
  wire::putU8(out, 182, static_cast<std::uint8_t>(p.station_state));
  return wire::seal(out, kCommandFrame.kind, kVersion, kCommandSize);
}

DropReason decode(ConstBytes in, CommandMessage& out) {
  if (const DropReason r = wire::checkFrame(in, kCommandFrame); r != DropReason::kNone) return r;
  CommandMessage m;
  hal::LinkCommand& p = m.payload;
  m.stamps = getStamps(in);
  p.control_mode = wire::getU8(in, 46);
  p.motion_mode = wire::getU8(in, 47);
  p.interface = static_cast<hal::LinkInterface>(wire::getU8(in, 48));  // checked below
  p.flags = wire::getU8(in, 49);
  p.epoch = wire::getU32(in, 50);
  getF64s(in, 54, p.offset_position);
  getF64s(in, 78, p.offset_quaternion);
  getF64s(in, 110, p.twist);
  getF64s(in, 158, p.base_twist);
  p.station_state = static_cast<hal::LinkState>(wire::getU8(in, 182));
  if (const DropReason r = check(p); r != DropReason::kNone) return r;
  out = m;
  return DropReason::kNone;
}

// ---- Status: tip position 46, tip quaternion 70, modes 102, 103, epoch 104, faults 108, HQP
// status 112, robot state 113, base twist 114, crc 138.

std::size_t encode(const StatusMessage& m, Bytes out) {
  assert(out.size() >= kStatusSize);
  const hal::LinkStatus& p = m.payload;
  putStamps(out, m.stamps);
  putF64s(out, 46, p.tip_position);
  putF64s(out, 70, p.tip_quaternion);
  wire::putU8(out, 102, p.control_mode);
  wire::putU8(out, 103, p.motion_mode);
  wire::putU32(out, 104, p.epoch);
  wire::putU32(out, 108, p.faults);
  wire::putU8(out, 112, p.hqp_status);
  wire::putU8(out, 113, static_cast<std::uint8_t>(p.robot_state));
  putF64s(out, 114, p.base_twist);
  return wire::seal(out, kStatusFrame.kind, kVersion, kStatusSize);
}

DropReason decode(ConstBytes in, StatusMessage& out) {
  if (const DropReason r = wire::checkFrame(in, kStatusFrame); r != DropReason::kNone) return r;
  StatusMessage m;
  hal::LinkStatus& p = m.payload;
  m.stamps = getStamps(in);
  getF64s(in, 46, p.tip_position);
  getF64s(in, 70, p.tip_quaternion);
  p.control_mode = wire::getU8(in, 102);
  p.motion_mode = wire::getU8(in, 103);
  p.epoch = wire::getU32(in, 104);
  p.faults = wire::getU32(in, 108);
  p.hqp_status = wire::getU8(in, 112);
  p.robot_state = static_cast<hal::LinkState>(wire::getU8(in, 113));  // checked below
  getF64s(in, 114, p.base_twist);
  if (const DropReason r = check(p); r != DropReason::kNone) return r;
  out = m;
  return DropReason::kNone;
}

}  // namespace teleloco::linkwire
