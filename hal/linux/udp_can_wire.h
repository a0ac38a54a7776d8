#pragma once
/// @file udp_can_wire.h
/// CAN over UDP (docs/protocols.md §2.6): one CAN frame per 20-byte datagram — magic "TC",
/// version, SocketCAN's can_id with its flag bits, DLC, eight data bytes — its encoder, its
/// decoder and the decoder's drop reasons. The wire carries any classic CAN frame (standard or
/// extended, data or remote, error frames); which of them a transport passes on is the
/// transport's business (hal/linux/udp_can). No allocation, no exceptions.

#include <cstddef>
#include <cstdint>

#include "hal/linux/can_transport.h"
#include "hal/linux/drop_counters.h"
#include "hal/linux/wire_bytes.h"

namespace teleloco::udpcan {

inline constexpr std::uint16_t kMagic = 0x4354;  ///< bytes 54 43, "TC"
inline constexpr std::uint8_t kVersion = 1;
inline constexpr std::size_t kDatagramSize = 20;

/// Field offsets (§2.6).
inline constexpr std::size_t kMagicAt = 0;
inline constexpr std::size_t kVersionAt = 2;
inline constexpr std::size_t kIdAt = 4;
inline constexpr std::size_t kDlcAt = 8;
inline constexpr std::size_t kDataAt = 12;

/// Why a datagram was dropped (§2.6, in the order checked); kNone: accepted.
enum class DropReason : std::uint8_t {
  kNone,
  kShort,
  kLong,
  kBadMagic,
  kBadVersion,
  kBadDlc,
  kBadId,
  kReservedNotZero,
  kCount,
};
const char* toString(DropReason reason);

/// Dropped datagrams by reason.
using DropCounters = wire::DropCountersOf<DropReason>;

/// Whether a frame may go on this wire: DLC ≤ 8, and an identifier ≤ 0x7FF unless the EFF or
/// the ERR flag is set. Here `frame.id` is SocketCAN's can_id, flags included.
bool encodable(const can::Frame& frame);

/// Writes the 20 bytes of `frame` (its id is the can_id, flags included) into out
/// (out.size() ≥ kDatagramSize and encodable(frame): the caller's contract, asserted); data
/// bytes at or past the DLC, and all of a remote frame's, go out as zero. Returns kDatagramSize.
std::size_t encode(const can::Frame& frame, wire::Bytes out);

/// Decodes one whole datagram; out (id = can_id with its flags) is written only on kNone.
DropReason decode(wire::ConstBytes in, can::Frame& out);

}  // namespace teleloco::udpcan
