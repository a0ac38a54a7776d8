#pragma once
/// @file arm_wire.h
/// The arm protocol of docs/protocols.md §1 (FCI-like): the messages as plain values, and their
/// explicit encoders and decoders. One copy serves both ends — the controller's driver
/// (hal/linux/udp_arm) and the arm emulator (sim_hal/devices/arm_server). Every decoder checks
/// framing, version, length, checksum and values before it writes anything to its output, and
/// names the reason when it drops a message. No allocation, no exceptions. The framing, the drop
/// reasons and the id order are the ones every protocol shares (wire_frame.h), named here too.

#include <array>
#include <cstddef>
#include <cstdint>

#include "hal/arm.h"
#include "hal/linux/wire_bytes.h"
#include "hal/linux/wire_frame.h"

namespace teleloco::armwire {

using wire::kMagic;
inline constexpr std::uint8_t kVersion = 1;
inline constexpr std::uint16_t kDefaultPort = 47100;

enum class Kind : std::uint8_t {
  kState = 0x01,
  kCommand = 0x02,
  kConnect = 0x10,
  kConnectReply = 0x11,
  kRequest = 0x12,
  kReply = 0x13,
};

using wire::kHeaderSize;
using wire::kChecksumSize;
inline constexpr std::size_t kStateSize = 259;
inline constexpr std::size_t kCommandSize = 75;
inline constexpr std::size_t kConnectSize = 12;
inline constexpr std::size_t kConnectReplySize = 15;
inline constexpr std::size_t kRequestSize = 15;
inline constexpr std::size_t kReplySize = 15;
inline constexpr std::size_t kMaxMessageSize = kStateSize;

/// The fixed length of a kind; 0 for a byte that is no kind.
std::size_t messageSize(std::uint8_t kind);

enum class ArmMode : std::uint8_t { kIdle = 0, kTorque = 1, kReflex = 2 };

enum ArmErrorBits : std::uint32_t {
  kErrorCommunication = 1u << 0,  ///< lost_command_limit cycles without a fresh command
  kErrorTorqueLimit = 1u << 1,    ///< this cycle's command exceeded τmax and was clipped
};
inline constexpr std::uint32_t kKnownErrors = 0x3u;

inline constexpr std::uint8_t kFlagFinished = 1u << 0;

struct StateMessage {
  std::uint64_t id = 0;          ///< the arm's millisecond tick
  std::int64_t stamp = 0;        ///< sample time on the arm's clock [ns]
  hal::JointArray q{};           ///< [rad]
  hal::JointArray dq{};          ///< [rad/s]
  hal::JointArray tau_measured{};///< [N·m]
  hal::JointArray tau_applied{}; ///< [N·m]
  std::uint32_t errors = 0;      ///< ArmErrorBits
  ArmMode mode = ArmMode::kIdle;
  float success_rate = 0.0f;     ///< of the last 100 cycles in torque control [1]
};

struct CommandMessage {
  std::uint64_t echo = 0;        ///< id of the newest state seen
  hal::JointArray tau{};         ///< whole joint torque, gravity included [N·m]
  std::uint8_t flags = 0;
};

struct ConnectMessage {
  std::uint8_t version = kVersion;  ///< the header's version: the controller's protocol
  std::uint16_t udp_port = 0;       ///< where the arm streams states to
};

enum class ConnectStatus : std::uint8_t { kAccepted = 0, kIncompatibleVersion = 1, kBusy = 2 };

struct ConnectReplyMessage {
  ConnectStatus status = ConnectStatus::kAccepted;
  std::uint16_t arm_version = kVersion;
  std::uint16_t udp_port = 0;       ///< the arm's port for commands
};

enum class RequestKind : std::uint8_t { kStartTorque = 1, kStopTorque = 2, kResetReflex = 3 };
enum class ReplyStatus : std::uint8_t { kDone = 0, kRefused = 1, kUnknown = 2 };

struct RequestMessage {
  std::uint32_t id = 0;
  RequestKind request = RequestKind::kStartTorque;
};

struct ReplyMessage {
  std::uint32_t id = 0;
  ReplyStatus status = ReplyStatus::kDone;
};

using wire::DropCounters;
using wire::DropReason;
using wire::toString;

/// Encoders write exactly the kind's size into out (out.size() ≥ that size: the caller's
/// contract, asserted) and return it.
std::size_t encode(const StateMessage& message, wire::Bytes out);
std::size_t encode(const CommandMessage& message, wire::Bytes out);
std::size_t encode(const ConnectMessage& message, wire::Bytes out);
std::size_t encode(const ConnectReplyMessage& message, wire::Bytes out);
std::size_t encode(const RequestMessage& message, wire::Bytes out);
std::size_t encode(const ReplyMessage& message, wire::Bytes out);

/// Decoders take one whole message; out is written only when they return kNone.
DropReason decode(wire::ConstBytes in, StateMessage& out);
DropReason decode(wire::ConstBytes in, CommandMessage& out);
DropReason decode(wire::ConstBytes in, ConnectMessage& out);  ///< accepts any version: the arm answers it
DropReason decode(wire::ConstBytes in, ConnectReplyMessage& out);
DropReason decode(wire::ConstBytes in, RequestMessage& out);
DropReason decode(wire::ConstBytes in, ReplyMessage& out);

/// The header's check alone (magic, version unless any_version, kind) for a TCP reader that has
/// read 6 bytes: the message's total length, or 0 with the reason.
std::size_t lengthFromHeader(wire::ConstBytes header, Kind expected, bool any_version, DropReason& reason);

using wire::newer;

}  // namespace teleloco::armwire
