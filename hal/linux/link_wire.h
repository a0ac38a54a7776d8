#pragma once
/// @file link_wire.h
/// The leader–follower link of docs/protocols.md §4: Command (station → robot) and Status
/// (robot → station) as plain values — the transport's sessions and stamps beside the HAL's
/// payload — and their explicit encoders and decoders, on the shared framing of §1.1
/// (wire_frame.h), each datagram authenticated under the pre-shared key (§4.7: XChaCha20-Poly1305
/// from libsodium over the datagram, nothing encrypted). One copy serves both ends. Every decoder
/// checks framing, length, checksum, tag and values before it writes anything to its output, and
/// names the reason when it drops a message. No allocation, no exceptions.

#include <array>
#include <cstddef>
#include <cstdint>

#include "hal/link.h"
#include "hal/linux/wire_bytes.h"
#include "hal/linux/wire_frame.h"
#include "hal/time.h"

namespace teleloco::linkwire {

inline constexpr std::uint8_t kVersion = 2;

enum class Kind : std::uint8_t {
  kCommand = 0x20,
  kStatus = 0x21,
};

inline constexpr std::size_t kCommandSize = 219;
inline constexpr std::size_t kStatusSize = 174;
inline constexpr std::size_t kMaxMessageSize = kCommandSize;
inline constexpr std::size_t kTagSize = 16;  ///< at length − 20, before the CRC

/// The pre-shared key of §4.7 (hal/linux/link_key.h reads and writes its file).
struct Key {
  static constexpr std::size_t kSize = 32;
  std::array<std::uint8_t, kSize> bytes{};
};

/// Largest deviation of a quaternion's norm from 1 that a decoder accepts.
inline constexpr double kQuaternionNormTolerance = 1e-6;

/// The transport's fields, offsets 6–61 of both kinds. Every time is on the sender's clock.
struct Stamps {
  std::uint64_t sender_session = 0;    ///< the sender's random session id, never 0 (§4.7)
  std::uint64_t receiver_session = 0;  ///< the receiver's session the sender means, 0: none yet
  std::uint64_t id = 0;              ///< the sender's counter in its session, from 1
  hal::Nanoseconds sent = 0;         ///< when this message was sent (t3 / t1) [ns]
  std::uint64_t echo = 0;            ///< id of the newest message of receiver_session, 0: none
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
/// contract, asserted), the tag under key included, and return it. They do not check values
/// (check() does).
std::size_t encode(const CommandMessage& message, const Key& key, wire::Bytes out);
std::size_t encode(const StatusMessage& message, const Key& key, wire::Bytes out);

/// Writes the header, the tag under key and the CRC around the fields already in place in out
/// (out.size() ≥ the kind's size, asserted); returns the kind's size. encode() ends with it; a
/// fuzz harness uses it to make its mutations authentic.
std::size_t seal(wire::Bytes out, Kind kind, const Key& key);

/// Decoders take one whole datagram; out is written only when they return kNone: kBadTag when
/// the tag does not verify under key, kBadValue for a sender session of 0, else as §1.8.
wire::DropReason decode(wire::ConstBytes in, const Key& key, CommandMessage& out);
wire::DropReason decode(wire::ConstBytes in, const Key& key, StatusMessage& out);

}  // namespace teleloco::linkwire
