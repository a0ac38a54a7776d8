#include "hal/linux/link_wire.h"

#include <sodium.h>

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

// ---- The transport's fields: sender session 6, receiver session 14, id 22, sent 30, echo 38,
// echo_sent 46, hold 54 (both kinds).

void putStamps(Bytes out, const Stamps& s) {
  wire::putU64(out, 6, s.sender_session);
  wire::putU64(out, 14, s.receiver_session);
  wire::putU64(out, 22, s.id);
  wire::putI64(out, 30, s.sent);
  wire::putU64(out, 38, s.echo);
  wire::putI64(out, 46, s.echo_sent);
  wire::putI64(out, 54, s.hold);
}

Stamps getStamps(ConstBytes in) {
  return {wire::getU64(in, 6),  wire::getU64(in, 14), wire::getU64(in, 22), wire::getI64(in, 30),
          wire::getU64(in, 38), wire::getI64(in, 46), wire::getI64(in, 54)};
}

// ---- The tag (§4.7): XChaCha20-Poly1305 over an empty message, the datagram before the tag as
// associated data; the nonce from the sender's session, the id and the kind, never sent.

using Nonce = std::array<std::uint8_t, crypto_aead_xchacha20poly1305_ietf_NPUBBYTES>;
static_assert(crypto_aead_xchacha20poly1305_ietf_ABYTES == kTagSize);
static_assert(crypto_aead_xchacha20poly1305_ietf_KEYBYTES == Key::kSize);

Nonce nonceOf(ConstBytes in, const wire::FrameSpec& spec) {
  Nonce nonce{};
  wire::putU64(nonce, 0, wire::getU64(in, 6));   // sender session
  wire::putU64(nonce, 8, wire::getU64(in, 22));  // id
  wire::putU8(nonce, 16, spec.kind);
  return nonce;
}

std::size_t tagAt(const wire::FrameSpec& spec) { return spec.size - wire::kChecksumSize - kTagSize; }

/// Writes the header, the tag and the checksum around the fields already in place.
std::size_t sealAuthenticated(Bytes out, const wire::FrameSpec& spec, const Key& key) {
  assert(out.size() >= spec.size);
  wire::putHeader(out, spec.kind, kVersion, spec.size);
  const std::size_t at = tagAt(spec);
  const Nonce nonce = nonceOf(out, spec);
  unsigned long long tag_size = 0;
  std::uint8_t none = 0;  // the empty message's place (libsodium's arguments are non-null)
  crypto_aead_xchacha20poly1305_ietf_encrypt_detached(&none, out.data() + at, &tag_size, &none, 0, out.data(), at,
                                                      nullptr, nonce.data(), key.bytes.data());
  return wire::seal(out, spec.kind, kVersion, spec.size);
}

/// The frame's checks (§1.8), then the tag's.
DropReason checkAuthenticated(ConstBytes in, const wire::FrameSpec& spec, const Key& key) {
  if (const DropReason r = wire::checkFrame(in, spec); r != DropReason::kNone) return r;
  const std::size_t at = tagAt(spec);
  const Nonce nonce = nonceOf(in, spec);
  std::uint8_t none = 0;  // the empty message's place (libsodium's arguments are non-null)
  const bool genuine = crypto_aead_xchacha20poly1305_ietf_decrypt_detached(&none, nullptr, &none, 0, in.data() + at,
                                                                           in.data(), at, nonce.data(),
                                                                           key.bytes.data()) == 0;
  return genuine ? DropReason::kNone : DropReason::kBadTag;
}

}  // namespace

std::size_t seal(Bytes out, Kind kind, const Key& key) {
  return sealAuthenticated(out, kind == Kind::kCommand ? kCommandFrame : kStatusFrame, key);
}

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

// ---- Command: modes 62, 63, interface 64, flags 65, epoch 66, offset position 70, offset
// quaternion 94, twist 126, base twist 174, station state 198, tag 199, crc 215.

std::size_t encode(const CommandMessage& m, const Key& key, Bytes out) {
  assert(out.size() >= kCommandSize);
  const hal::LinkCommand& p = m.payload;
  putStamps(out, m.stamps);
  wire::putU8(out, 62, p.control_mode);
  wire::putU8(out, 63, p.motion_mode);
  wire::putU8(out, 64, static_cast<std::uint8_t>(p.interface));
  wire::putU8(out, 65, p.flags);
  wire::putU32(out, 66, p.epoch);
  putF64s(out, 70, p.offset_position);
  putF64s(out, 94, p.offset_quaternion);
  putF64s(out, 126, p.twist);
  putF64s(out, 174, p.base_twist);
  wire::putU8(out, 198, static_cast<std::uint8_t>(p.station_state));
  return sealAuthenticated(out, kCommandFrame, key);
}

DropReason decode(ConstBytes in, const Key& key, CommandMessage& out) {
  if (const DropReason r = checkAuthenticated(in, kCommandFrame, key); r != DropReason::kNone) return r;
  CommandMessage m;
  hal::LinkCommand& p = m.payload;
  m.stamps = getStamps(in);
  p.control_mode = wire::getU8(in, 62);
  p.motion_mode = wire::getU8(in, 63);
  p.interface = static_cast<hal::LinkInterface>(wire::getU8(in, 64));  // checked below
  p.flags = wire::getU8(in, 65);
  p.epoch = wire::getU32(in, 66);
  getF64s(in, 70, p.offset_position);
  getF64s(in, 94, p.offset_quaternion);
  getF64s(in, 126, p.twist);
  getF64s(in, 174, p.base_twist);
  p.station_state = static_cast<hal::LinkState>(wire::getU8(in, 198));
  if (const DropReason r = check(p); r != DropReason::kNone) return r;
  if (m.stamps.sender_session == 0) return DropReason::kBadValue;
  out = m;
  return DropReason::kNone;
}

// ---- Status: tip position 62, tip quaternion 86, modes 118, 119, epoch 120, faults 124, HQP
// status 128, robot state 129, base twist 130, tag 154, crc 170.

std::size_t encode(const StatusMessage& m, const Key& key, Bytes out) {
  assert(out.size() >= kStatusSize);
  const hal::LinkStatus& p = m.payload;
  putStamps(out, m.stamps);
  putF64s(out, 62, p.tip_position);
  putF64s(out, 86, p.tip_quaternion);
  wire::putU8(out, 118, p.control_mode);
  wire::putU8(out, 119, p.motion_mode);
  wire::putU32(out, 120, p.epoch);
  wire::putU32(out, 124, p.faults);
  wire::putU8(out, 128, p.hqp_status);
  wire::putU8(out, 129, static_cast<std::uint8_t>(p.robot_state));
  putF64s(out, 130, p.base_twist);
  return sealAuthenticated(out, kStatusFrame, key);
}

DropReason decode(ConstBytes in, const Key& key, StatusMessage& out) {
  if (const DropReason r = checkAuthenticated(in, kStatusFrame, key); r != DropReason::kNone) return r;
  StatusMessage m;
  hal::LinkStatus& p = m.payload;
  m.stamps = getStamps(in);
  getF64s(in, 62, p.tip_position);
  getF64s(in, 86, p.tip_quaternion);
  p.control_mode = wire::getU8(in, 118);
  p.motion_mode = wire::getU8(in, 119);
  p.epoch = wire::getU32(in, 120);
  p.faults = wire::getU32(in, 124);
  p.hqp_status = wire::getU8(in, 128);
  p.robot_state = static_cast<hal::LinkState>(wire::getU8(in, 129));  // checked below
  getF64s(in, 130, p.base_twist);
  if (const DropReason r = check(p); r != DropReason::kNone) return r;
  if (m.stamps.sender_session == 0) return DropReason::kBadValue;
  out = m;
  return DropReason::kNone;
}

}  // namespace teleloco::linkwire
