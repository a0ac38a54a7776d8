#include "hal/linux/udp_can_wire.h"

#include <cassert>

namespace teleloco::udpcan {
namespace {

constexpr std::size_t kReservedAt = 3;        // one byte: puts the id at offset 4
constexpr std::size_t kPadAt = 9;             // three bytes after the DLC, as in struct can_frame
constexpr std::size_t kPadSize = 3;
constexpr std::size_t kDataSize = 8;

/// A standard frame's identifier fits 11 bits; an extended one's 29; an error frame's is its
/// error class (any of the 29 bits).
bool idFits(std::uint32_t can_id) {
  return (can_id & (can::kExtendedFlag | can::kErrorFlag)) || (can_id & can::kExtendedIdMask) <= can::kStandardIdMask;
}

/// How many data bytes a frame carries on the wire: none for a remote frame.
std::size_t payloadBytes(std::uint32_t can_id, std::uint8_t dlc) { return (can_id & can::kRemoteFlag) ? 0 : dlc; }

}  // namespace

const char* toString(DropReason reason) {
  switch (reason) {
    case DropReason::kNone: return "none";
    case DropReason::kShort: return "short";
    case DropReason::kLong: return "long";
    case DropReason::kBadMagic: return "bad magic";
    case DropReason::kBadVersion: return "bad version";
    case DropReason::kBadDlc: return "bad DLC";
    case DropReason::kBadId: return "bad id";
    case DropReason::kReservedNotZero: return "reserved not zero";
    case DropReason::kCount: break;
  }
  return "unknown";
}

bool encodable(const can::Frame& frame) {
  return frame.dlc <= kDataSize && idFits(frame.id);
}

std::size_t encode(const can::Frame& frame, wire::Bytes out) {
  assert(out.size() >= kDatagramSize && encodable(frame));
  wire::putU16(out, kMagicAt, kMagic);
  wire::putU8(out, kVersionAt, kVersion);
  wire::putU8(out, kReservedAt, 0);
  wire::putU32(out, kIdAt, frame.id);
  wire::putU8(out, kDlcAt, frame.dlc);
  for (std::size_t i = 0; i < kPadSize; ++i) wire::putU8(out, kPadAt + i, 0);
  const std::size_t used = payloadBytes(frame.id, frame.dlc);
  for (std::size_t i = 0; i < kDataSize; ++i) wire::putU8(out, kDataAt + i, i < used ? frame.data[i] : 0);
  return kDatagramSize;
}

DropReason decode(wire::ConstBytes in, can::Frame& out) {
  if (in.size() < kDatagramSize) return DropReason::kShort;
  if (in.size() > kDatagramSize) return DropReason::kLong;
  if (wire::getU16(in, kMagicAt) != kMagic) return DropReason::kBadMagic;
  if (wire::getU8(in, kVersionAt) != kVersion) return DropReason::kBadVersion;
  const std::uint8_t dlc = wire::getU8(in, kDlcAt);
  if (dlc > kDataSize) return DropReason::kBadDlc;
  const std::uint32_t can_id = wire::getU32(in, kIdAt);
  if (!idFits(can_id)) return DropReason::kBadId;
  bool reserved_zero = wire::getU8(in, kReservedAt) == 0;
  for (std::size_t i = 0; i < kPadSize; ++i) reserved_zero = reserved_zero && wire::getU8(in, kPadAt + i) == 0;
  const std::size_t used = payloadBytes(can_id, dlc);
  for (std::size_t i = used; i < kDataSize; ++i) reserved_zero = reserved_zero && wire::getU8(in, kDataAt + i) == 0;
  if (!reserved_zero) return DropReason::kReservedNotZero;
  out.id = can_id;
  out.dlc = dlc;
  for (std::size_t i = 0; i < kDataSize; ++i) out.data[i] = wire::getU8(in, kDataAt + i);
  return DropReason::kNone;
}

}  // namespace teleloco::udpcan
