#pragma once
/// @file wire_frame.h
/// The framing every teleloco message shares (docs/protocols.md §1.1): magic, version, kind,
/// length, payload, CRC-32; the drop reasons of §1.8 and their counters; serial-number order of
/// ids. One copy for every protocol on it — the arm's (arm_wire) and the link's (link_wire). A
/// protocol adds its kinds, their fixed lengths and its payload codecs. No allocation, no
/// exceptions.

#include <cstddef>
#include <cstdint>
#include <optional>

#include "hal/linux/drop_counters.h"
#include "hal/linux/wire_bytes.h"

namespace teleloco::wire {

inline constexpr std::uint16_t kMagic = 0x4C54;  ///< bytes 54 4C, "TL"
inline constexpr std::size_t kHeaderSize = 6;
inline constexpr std::size_t kChecksumSize = 4;

/// Why a message was dropped (docs/protocols.md §1.8); kNone: accepted.
enum class DropReason : std::uint8_t {
  kNone,
  kShort,
  kLong,
  kBadMagic,
  kBadVersion,
  kBadKind,
  kBadLength,
  kBadChecksum,
  kNonFinite,
  kBadValue,
  kStale,
  kForeign,     ///< from an address or port other than the configured peer's (§4.7)
  kBadTag,      ///< an authentication tag that does not verify (§4.7)
  kBadSession,  ///< from a retired session, or meant for another (§4.7)
  kUnbound,     ///< from a session not bound (yet): the handshake's candidate (§4.7)
  kCount,
};
const char* toString(DropReason reason);

/// Dropped messages by reason.
using DropCounters = DropCountersOf<DropReason>;

/// One kind as a receiver expects it: its byte, its fixed length (header and checksum
/// included) and the version it must carry (nullopt: any, for a message that negotiates it).
struct FrameSpec {
  std::uint8_t kind = 0;
  std::size_t size = 0;
  std::optional<std::uint8_t> version;
};

/// Writes the header (magic, version, kind, length) of a message of size bytes.
void putHeader(Bytes out, std::uint8_t kind, std::uint8_t version, std::size_t size);

/// Writes the header and the checksum around a payload already in place at [6, size − 4);
/// out.size() ≥ size is the caller's contract (asserted). Returns size.
std::size_t seal(Bytes out, std::uint8_t kind, std::uint8_t version, std::size_t size);

/// The header's check alone (magic, version, kind, length field), for a stream reader that has
/// read 6 bytes: spec.size, or 0 with the reason.
std::size_t lengthFromHeader(ConstBytes header, const FrameSpec& spec, DropReason& reason);

/// The whole frame's check, in the order of §1.8: short, the header, short/long against the
/// kind's length, checksum. kNone if the payload may be decoded.
DropReason checkFrame(ConstBytes in, const FrameSpec& spec);

/// Serial-number order of ids (RFC 1982 style): a is newer than b, across wrap-around.
inline bool newer(std::uint64_t a, std::uint64_t b) { return static_cast<std::int64_t>(a - b) > 0; }

}  // namespace teleloco::wire
