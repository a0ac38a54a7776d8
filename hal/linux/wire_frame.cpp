#include "hal/linux/wire_frame.h"

#include <cassert>

namespace teleloco::wire {

const char* toString(DropReason reason) {
  switch (reason) {
    case DropReason::kNone: return "none";
    case DropReason::kShort: return "short";
    case DropReason::kLong: return "long";
    case DropReason::kBadMagic: return "bad magic";
    case DropReason::kBadVersion: return "bad version";
    case DropReason::kBadKind: return "bad kind";
    case DropReason::kBadLength: return "bad length";
    case DropReason::kBadChecksum: return "bad checksum";
    case DropReason::kNonFinite: return "non-finite";
    case DropReason::kBadValue: return "bad value";
    case DropReason::kStale: return "stale";
    case DropReason::kForeign: return "foreign";
    case DropReason::kBadTag: return "bad tag";
    case DropReason::kBadSession: return "bad session";
    case DropReason::kUnbound: return "unbound";
    case DropReason::kCount: break;
  }
  return "unknown";
}

void putHeader(Bytes out, std::uint8_t kind, std::uint8_t version, std::size_t size) {
  assert(out.size() >= size && size >= kHeaderSize + kChecksumSize && size <= 0xFFFF);
  putU16(out, 0, kMagic);
  putU8(out, 2, version);
  putU8(out, 3, kind);
  putU16(out, 4, static_cast<std::uint16_t>(size));
}

std::size_t seal(Bytes out, std::uint8_t kind, std::uint8_t version, std::size_t size) {
  putHeader(out, kind, version, size);
  putU32(out, size - kChecksumSize, crc32(out.first(size - kChecksumSize)));
  return size;
}

std::size_t lengthFromHeader(ConstBytes header, const FrameSpec& spec, DropReason& reason) {
  reason = DropReason::kNone;
  if (header.size() < kHeaderSize) reason = DropReason::kShort;
  else if (getU16(header, 0) != kMagic) reason = DropReason::kBadMagic;
  else if (spec.version && getU8(header, 2) != *spec.version) reason = DropReason::kBadVersion;
  else if (getU8(header, 3) != spec.kind) reason = DropReason::kBadKind;
  else if (getU16(header, 4) != spec.size) reason = DropReason::kBadLength;
  return reason == DropReason::kNone ? spec.size : 0;
}

DropReason checkFrame(ConstBytes in, const FrameSpec& spec) {
  if (in.size() < kHeaderSize) return DropReason::kShort;
  DropReason reason = DropReason::kNone;
  const std::size_t size = lengthFromHeader(in.first(kHeaderSize), spec, reason);
  if (size == 0) return reason;
  if (in.size() < size) return DropReason::kShort;
  if (in.size() > size) return DropReason::kLong;
  if (getU32(in, size - kChecksumSize) != crc32(in.first(size - kChecksumSize))) {
    return DropReason::kBadChecksum;
  }
  return DropReason::kNone;
}

}  // namespace teleloco::wire
