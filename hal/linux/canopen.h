#pragma once
/// @file canopen.h
/// The CANopen (CiA 301) and CiA 402 frames of docs/protocols.md §2 — one set of builders and
/// parsers for the controller's master and for the drive emulator. Plain functions over
/// can::Frame; no allocation, no exceptions.

#include <cstdint>
#include <span>

#include "hal/linux/can_transport.h"

namespace teleloco::canopen {

// --- COB-ID bases (add the node id) ---
inline constexpr std::uint32_t kNmtId = 0x000;
inline constexpr std::uint32_t kSyncId = 0x080;
inline constexpr std::uint32_t kEmcyBase = 0x080;
inline constexpr std::uint32_t kTpdo1Base = 0x180;
inline constexpr std::uint32_t kRpdo1Base = 0x200;
inline constexpr std::uint32_t kTpdo2Base = 0x280;
inline constexpr std::uint32_t kSdoResponseBase = 0x580;
inline constexpr std::uint32_t kSdoRequestBase = 0x600;
inline constexpr std::uint32_t kHeartbeatBase = 0x700;

enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};

enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};

// --- object dictionary entries used (docs/protocols.md §2.2) ---
namespace od {
inline constexpr std::uint16_t kDeviceType = 0x1000;
inline constexpr std::uint16_t kErrorRegister = 0x1001;
inline constexpr std::uint16_t kConsumerHeartbeat = 0x1016;
inline constexpr std::uint16_t kProducerHeartbeat = 0x1017;
inline constexpr std::uint16_t kRpdo1Communication = 0x1400;
inline constexpr std::uint16_t kRpdo1Mapping = 0x1600;
inline constexpr std::uint16_t kTpdo1Communication = 0x1800;
inline constexpr std::uint16_t kTpdo2Communication = 0x1801;
inline constexpr std::uint16_t kTpdo1Mapping = 0x1A00;
inline constexpr std::uint16_t kTpdo2Mapping = 0x1A01;
inline constexpr std::uint16_t kAbortConnectionOption = 0x6007;
inline constexpr std::uint16_t kErrorCode = 0x603F;
inline constexpr std::uint16_t kControlword = 0x6040;
inline constexpr std::uint16_t kStatusword = 0x6041;
inline constexpr std::uint16_t kQuickStopOption = 0x605A;
inline constexpr std::uint16_t kModesOfOperation = 0x6060;
inline constexpr std::uint16_t kModesOfOperationDisplay = 0x6061;
inline constexpr std::uint16_t kPositionActual = 0x6064;
inline constexpr std::uint16_t kVelocityActual = 0x606C;
inline constexpr std::uint16_t kProfileAcceleration = 0x6083;
inline constexpr std::uint16_t kProfileDeceleration = 0x6084;
inline constexpr std::uint16_t kQuickStopDeceleration = 0x6085;
inline constexpr std::uint16_t kInterpolationPeriod = 0x60C2;
inline constexpr std::uint16_t kTargetVelocity = 0x60FF;
/// A PDO mapping entry: index << 16 | sub-index << 8 | bit length.
constexpr std::uint32_t mapping(std::uint16_t index, std::uint8_t sub, std::uint8_t bits) {
  return std::uint32_t{index} << 16 | std::uint32_t{sub} << 8 | bits;
}
inline constexpr std::uint32_t kPdoInvalid = 1u << 31;  ///< COB-ID bit 31: the PDO is off
}  // namespace od

inline constexpr std::int8_t kModeProfileVelocity = 3;
inline constexpr std::int8_t kModeCyclicSynchronousVelocity = 9;

// --- CiA 402 power state machine ---
namespace controlword {
inline constexpr std::uint16_t kDisableVoltage = 0x0000;
inline constexpr std::uint16_t kQuickStop = 0x0002;
inline constexpr std::uint16_t kShutdown = 0x0006;
inline constexpr std::uint16_t kSwitchOn = 0x0007;
inline constexpr std::uint16_t kEnableOperation = 0x000F;
inline constexpr std::uint16_t kFaultReset = 0x0080;  ///< acts on the rising edge of bit 7
}  // namespace controlword

enum class PowerState : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,
};
PowerState decodeStatusword(std::uint16_t statusword);
/// The statusword of a state (bits 0–6 only), for the emulator.
std::uint16_t statuswordOf(PowerState state);
const char* toString(PowerState state);

// --- SDO (expedited only) ---
namespace sdo {
inline constexpr std::uint32_t kTimeout = 0x05040000;
inline constexpr std::uint32_t kBadCommand = 0x05040001;
inline constexpr std::uint32_t kWriteOnly = 0x06010001;
inline constexpr std::uint32_t kReadOnly = 0x06010002;
inline constexpr std::uint32_t kNoObject = 0x06020000;
inline constexpr std::uint32_t kCannotMap = 0x06040041;
inline constexpr std::uint32_t kLengthMismatch = 0x06070010;
inline constexpr std::uint32_t kNoSubIndex = 0x06090011;
inline constexpr std::uint32_t kInvalidValue = 0x06090030;
inline constexpr std::uint32_t kGeneralError = 0x08000000;
inline constexpr std::uint32_t kRefusedInState = 0x08000022;
/// CiA 301's text for an abort code ("unknown abort code" otherwise).
const char* abortText(std::uint32_t code);
}  // namespace sdo

enum class SdoKind : std::uint8_t {
  kDownloadRequest,   ///< write: value, size
  kDownloadResponse,
  kUploadRequest,     ///< read
  kUploadResponse,    ///< value, size
  kAbort,             ///< value = abort code
};

struct Sdo {
  SdoKind kind = SdoKind::kUploadRequest;
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint32_t value = 0;  ///< little-endian bytes 4–7, zero-extended to its size
  std::uint8_t size = 4;    ///< data bytes (1–4) of a download request or upload response
};

can::Frame sdoRequest(std::uint8_t node, const Sdo& sdo);   ///< controller → drive, 0x600 + node
can::Frame sdoResponse(std::uint8_t node, const Sdo& sdo);  ///< drive → controller, 0x580 + node
/// Parses the 8 bytes of an SDO frame (either direction); false if malformed (DLC ≠ 8, unknown
/// command specifier, segmented transfer).
bool parseSdo(const can::Frame& frame, bool request, Sdo& sdo);
/// The index and sub-index (bytes 1–3) of an 8-byte SDO frame whatever its command byte, to
/// address the abort that answers a request parseSdo() refuses; false if the DLC is not 8.
bool parseSdoAddress(const can::Frame& frame, std::uint16_t& index, std::uint8_t& sub);

// --- NMT, heartbeat, SYNC, EMCY, PDOs ---
can::Frame nmt(NmtCommand command, std::uint8_t node);
can::Frame heartbeat(std::uint8_t node, NmtState state);
can::Frame sync();
can::Frame emcy(std::uint8_t node, std::uint16_t code, std::uint8_t error_register);
can::Frame rpdo1(std::uint8_t node, std::uint16_t controlword, std::int32_t target_velocity);
can::Frame tpdo1(std::uint8_t node, std::uint16_t statusword, std::int32_t velocity_actual);
can::Frame tpdo2(std::uint8_t node, std::int32_t position_actual);

/// PDO and EMCY payloads; false if the DLC is not the one of docs/protocols.md §2.1.
bool parseRpdo1(const can::Frame& frame, std::uint16_t& controlword, std::int32_t& target_velocity);
bool parseTpdo1(const can::Frame& frame, std::uint16_t& statusword, std::int32_t& velocity_actual);
bool parseTpdo2(const can::Frame& frame, std::int32_t& position_actual);
bool parseEmcy(const can::Frame& frame, std::uint16_t& code, std::uint8_t& error_register);

/// PDOs of any mapping (CiA 301: the mapped objects packed little-endian in mapping order).
/// bits[i] is entry i's length (8, 16 or 32); at most 8 entries and 64 bits.
/// The PDO's length in bytes, or −1 if `bits` is no such mapping.
int pdoLength(std::span<const std::uint8_t> bits);
/// values[i] in bits[i] bits on `cob_id`, DLC = pdoLength(bits) (DLC 0 for an invalid mapping).
can::Frame pdo(std::uint32_t cob_id, std::span<const std::uint8_t> bits,
               std::span<const std::uint32_t> values);
/// values[i] zero-extended from bits[i] bits; false (values untouched) if the mapping is invalid,
/// `values` is shorter than it, or the DLC is not its length.
bool parsePdo(const can::Frame& frame, std::span<const std::uint8_t> bits,
              std::span<std::uint32_t> values);

/// The node of a frame whose COB-ID is base + node (1–127), else 0.
std::uint8_t nodeOf(const can::Frame& frame, std::uint32_t base);

// --- bus load (docs/protocols.md §2.4) ---
/// Worst-case bits of a CAN 2.0A frame with `dlc` data bytes: 47 + 8·dlc plus ⌊(33 + 8·dlc)/4⌋
/// stuff bits.
constexpr int worstCaseFrameBits(int dlc) { return 47 + 8 * dlc + (33 + 8 * dlc) / 4; }

}  // namespace teleloco::canopen
