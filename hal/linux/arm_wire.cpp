#include "hal/linux/arm_wire.h"

#include <cassert>
#include <cmath>

namespace teleloco::armwire {
namespace {

using wire::Bytes;
using wire::ConstBytes;

constexpr std::size_t kJointBytes = 8 * hal::kArmJoints;

/// The frame as this protocol expects a kind.
wire::FrameSpec spec(Kind kind, bool any_version) {
  return {static_cast<std::uint8_t>(kind), messageSize(static_cast<std::uint8_t>(kind)),
          any_version ? std::nullopt : std::optional<std::uint8_t>(kVersion)};
}

std::size_t seal(Bytes out, Kind kind, std::uint8_t version) {
  const auto byte = static_cast<std::uint8_t>(kind);
  return wire::seal(out, byte, version, messageSize(byte));
}

DropReason checkFrame(ConstBytes in, Kind kind, bool any_version) {
  return wire::checkFrame(in, spec(kind, any_version));
}

void putJoints(Bytes out, std::size_t at, const hal::JointArray& values) {
  for (std::size_t i = 0; i < values.size(); ++i) wire::putF64(out, at + 8 * i, values[i]);
}

/// Reads seven f64; false if any is not finite.
bool getJoints(ConstBytes in, std::size_t at, hal::JointArray& values) {
  bool finite = true;
  for (std::size_t i = 0; i < values.size(); ++i) {
    values[i] = wire::getF64(in, at + 8 * i);
    finite = finite && std::isfinite(values[i]);
  }
  return finite;
}

}  // namespace

std::size_t messageSize(std::uint8_t kind) {
  switch (static_cast<Kind>(kind)) {
    case Kind::kState: return kStateSize;
    case Kind::kCommand: return kCommandSize;
    case Kind::kConnect: return kConnectSize;
    case Kind::kConnectReply: return kConnectReplySize;
    case Kind::kRequest: return kRequestSize;
    case Kind::kReply: return kReplySize;
  }
  return 0;
}

std::size_t lengthFromHeader(ConstBytes header, Kind expected, bool any_version, DropReason& reason) {
  return wire::lengthFromHeader(header, spec(expected, any_version), reason);
}

// ---- State: id 6, stamp 14, q 22, dq 78, tau_measured 134, tau_applied 190, errors 246,
// mode 250, success rate 251, crc 255.

std::size_t encode(const StateMessage& m, Bytes out) {
  assert(out.size() >= kStateSize);
  wire::putU64(out, 6, m.id);
  wire::putI64(out, 14, m.stamp);
  putJoints(out, 22, m.q);
  putJoints(out, 22 + kJointBytes, m.dq);
  putJoints(out, 22 + 2 * kJointBytes, m.tau_measured);
  putJoints(out, 22 + 3 * kJointBytes, m.tau_applied);
  wire::putU32(out, 246, m.errors);
  wire::putU8(out, 250, static_cast<std::uint8_t>(m.mode));
  wire::putF32(out, 251, m.success_rate);
  return seal(out, Kind::kState, kVersion);
}

DropReason decode(ConstBytes in, StateMessage& out) {
  if (const DropReason r = checkFrame(in, Kind::kState, false); r != DropReason::kNone) return r;
  StateMessage m;
  m.id = wire::getU64(in, 6);
  m.stamp = wire::getI64(in, 14);
  bool finite = getJoints(in, 22, m.q);
  finite = getJoints(in, 22 + kJointBytes, m.dq) && finite;
  finite = getJoints(in, 22 + 2 * kJointBytes, m.tau_measured) && finite;
  finite = getJoints(in, 22 + 3 * kJointBytes, m.tau_applied) && finite;
  m.success_rate = wire::getF32(in, 251);
  if (!finite || !std::isfinite(m.success_rate)) return DropReason::kNonFinite;
  m.errors = wire::getU32(in, 246);
  const std::uint8_t mode = wire::getU8(in, 250);
  if (mode > static_cast<std::uint8_t>(ArmMode::kReflex) || (m.errors & ~kKnownErrors) != 0 ||
      m.success_rate < 0.0f || m.success_rate > 1.0f) {
    return DropReason::kBadValue;
  }
  m.mode = static_cast<ArmMode>(mode);
  out = m;
  return DropReason::kNone;
}

// ---- Command: echo 6, tau 14, flags 70, crc 71.

std::size_t encode(const CommandMessage& m, Bytes out) {
  assert(out.size() >= kCommandSize);
  wire::putU64(out, 6, m.echo);
  putJoints(out, 14, m.tau);
  wire::putU8(out, 70, m.flags);
  return seal(out, Kind::kCommand, kVersion);
}

DropReason decode(ConstBytes in, CommandMessage& out) {
  if (const DropReason r = checkFrame(in, Kind::kCommand, false); r != DropReason::kNone) return r;
  CommandMessage m;
  m.echo = wire::getU64(in, 6);
  if (!getJoints(in, 14, m.tau)) return DropReason::kNonFinite;
  m.flags = wire::getU8(in, 70);
  if ((m.flags & ~kFlagFinished) != 0) return DropReason::kBadValue;
  out = m;
  return DropReason::kNone;
}

// ---- Connect: udp port 6, crc 8.

std::size_t encode(const ConnectMessage& m, Bytes out) {
  assert(out.size() >= kConnectSize);
  wire::putU16(out, 6, m.udp_port);
  return seal(out, Kind::kConnect, m.version);
}

DropReason decode(ConstBytes in, ConnectMessage& out) {
  if (const DropReason r = checkFrame(in, Kind::kConnect, true); r != DropReason::kNone) return r;
  const std::uint16_t port = wire::getU16(in, 6);
  if (port == 0) return DropReason::kBadValue;
  out = ConnectMessage{wire::getU8(in, 2), port};
  return DropReason::kNone;
}

// ---- ConnectReply: status 6, arm version 7, udp port 9, crc 11.

std::size_t encode(const ConnectReplyMessage& m, Bytes out) {
  assert(out.size() >= kConnectReplySize);
  wire::putU8(out, 6, static_cast<std::uint8_t>(m.status));
  wire::putU16(out, 7, m.arm_version);
  wire::putU16(out, 9, m.udp_port);
  return seal(out, Kind::kConnectReply, kVersion);
}

DropReason decode(ConstBytes in, ConnectReplyMessage& out) {
  if (const DropReason r = checkFrame(in, Kind::kConnectReply, false); r != DropReason::kNone) return r;
  const std::uint8_t status = wire::getU8(in, 6);
  const std::uint16_t port = wire::getU16(in, 9);
  if (status > static_cast<std::uint8_t>(ConnectStatus::kBusy)) return DropReason::kBadValue;
  if (status == static_cast<std::uint8_t>(ConnectStatus::kAccepted) && port == 0) return DropReason::kBadValue;
  out = ConnectReplyMessage{static_cast<ConnectStatus>(status), wire::getU16(in, 7), port};
  return DropReason::kNone;
}

// ---- Request and Reply: id 6, request / status 10, crc 11.

std::size_t encode(const RequestMessage& m, Bytes out) {
  assert(out.size() >= kRequestSize);
  wire::putU32(out, 6, m.id);
  wire::putU8(out, 10, static_cast<std::uint8_t>(m.request));
  return seal(out, Kind::kRequest, kVersion);
}

DropReason decode(ConstBytes in, RequestMessage& out) {
  if (const DropReason r = checkFrame(in, Kind::kRequest, false); r != DropReason::kNone) return r;
  // An unknown request is answered (status 2), not dropped: the value passes through.
  out = RequestMessage{wire::getU32(in, 6), static_cast<RequestKind>(wire::getU8(in, 10))};
  return DropReason::kNone;
}

std::size_t encode(const ReplyMessage& m, Bytes out) {
  assert(out.size() >= kReplySize);
  wire::putU32(out, 6, m.id);
  wire::putU8(out, 10, static_cast<std::uint8_t>(m.status));
  return seal(out, Kind::kReply, kVersion);
}

DropReason decode(ConstBytes in, ReplyMessage& out) {
  if (const DropReason r = checkFrame(in, Kind::kReply, false); r != DropReason::kNone) return r;
  const std::uint8_t status = wire::getU8(in, 10);
  if (status > static_cast<std::uint8_t>(ReplyStatus::kUnknown)) return DropReason::kBadValue;
  out = ReplyMessage{wire::getU32(in, 6), static_cast<ReplyStatus>(status)};
  return DropReason::kNone;
}

}  // namespace teleloco::armwire
