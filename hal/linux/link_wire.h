#pragma once
/// @file link_wire.h
/// The leader–follower link of docs/protocols.md §4: Command (station → robot) and Status
/// (robot → station) as plain values — the transport's stamps beside the HAL's payload — and
/// their explicit encoders and decoders, on the shared framing of §1.1 (wire_frame.h). One copy
/// serves both ends. Every decoder checks framing, length, checksum and values before it writes
/// anything to its output, and names the reason when it drops a message. No allocation, no
/// exceptions.

#include <cstddef>
#include <cstdint>

#include "hal/link.h"
#include "hal/linux/wire_bytes.h"
#include "hal/linux/wire_frame.h"
#include "hal/time.h"

namespace teleloco::linkwire {

inline constexpr std::uint8_t kVersion = 1;

enum class Kind : std::uint8_t {
  kCommand = 0x20,
  kStatus = 0x21,
};

inline constexpr std::size_t kCommandSize = 187;
inline constexpr std::size_t kStatusSize = 142;
inline constexpr std::size_t kMaxMessageSize = kCommandSize;

/// Largest deviation of a quaternion's norm from 1 that a decoder accepts.
inline constexpr double kQuaternionNormTolerance = 1e-6;

/// The transport's fields, offsets 6–45 of both kinds. Every time is on the sender's clock.
struct Stamps {
  std::uint64_t id = 0;              ///< the sender's counter, from 1
  hal::Nanoseconds sent = 0;         ///< when this message was sent (t3 / t1) [ns]
  std::uint64_t echo = 0;            ///< id of the newest message received, 0 before the first
  hal::Nanoseconds echo_sent = 0;    ///< that message's own send time, copied back [ns]
  hal::Nanoseconds hold = 0;         ///< how long the sender held it: sent − its arrival [ns]
};

/// One message: the stamps and the payload (hal::LinkCommand or hal::LinkStatus).
template <class Payload>
struct Message {
  Stamps stamps{};
  Payload payload{};
};
using CommandMessage = Message<hal::LinkCommand>;
using StatusMessage = Message<hal::LinkStatus>;

/// The value checks of §4.2 / §4.3 on a payload: kNonFinite, kBadValue (mode, interface, link
/// state out of range, unknown flag bits, a quaternion whose norm is not 1 ± 1e-6) or kNone.
/// The decoders apply them; a sender uses them to refuse what its peer would drop.
wire::DropReason check(const hal::LinkCommand& payload);
wire::DropReason check(const hal::LinkStatus& payload);

/// Encoders write exactly the kind's size into out (out.size() ≥ that size: the caller's
/// contract, asserted) and return it. They do not check values (check() does).
std::size_t encode(const CommandMessage& message, wire::Bytes out);
std::size_t encode(const StatusMessage& message, wire::Bytes out);

/// Decoders take one whole datagram; out is written only when they return kNone.
wire::DropReason decode(wire::ConstBytes in, CommandMessage& out);
wire::DropReason decode(wire::ConstBytes in, StatusMessage& out);

}  // namespace teleloco::linkwire
