#include "hal/linux/canopen.h"

#include "hal/linux/wire_bytes.h"

namespace teleloco::canopen {
namespace {

// The frame's bytes through the one little-endian codec of the wire formats.
void putU16(can::Frame& f, std::size_t at, std::uint16_t v) { wire::putU16(f.data, at, v); }
void putU32(can::Frame& f, std::size_t at, std::uint32_t v) { wire::putU32(f.data, at, v); }
std::uint16_t getU16(const can::Frame& f, std::size_t at) { return wire::getU16(f.data, at); }
std::uint32_t getU32(const can::Frame& f, std::size_t at) { return wire::getU32(f.data, at); }

can::Frame frame(std::uint32_t id, std::uint8_t dlc) {
  can::Frame f;
  f.id = id;
  f.dlc = dlc;
  return f;
}

std::uint32_t sizeMask(std::uint8_t size) { return size >= 4 ? 0xFFFFFFFFu : (1u << (8 * size)) - 1u; }

}  // namespace

PowerState decodeStatusword(std::uint16_t sw) {
  if ((sw & 0x4F) == 0x00) return PowerState::kNotReadyToSwitchOn;
  if ((sw & 0x4F) == 0x40) return PowerState::kSwitchOnDisabled;
  if ((sw & 0x6F) == 0x21) return PowerState::kReadyToSwitchOn;
  if ((sw & 0x6F) == 0x23) return PowerState::kSwitchedOn;
  if ((sw & 0x6F) == 0x27) return PowerState::kOperationEnabled;
  if ((sw & 0x6F) == 0x07) return PowerState::kQuickStopActive;
  if ((sw & 0x4F) == 0x0F) return PowerState::kFaultReactionActive;
  if ((sw & 0x4F) == 0x08) return PowerState::kFault;
  return PowerState::kUnknown;
}

std::uint16_t statuswordOf(PowerState state) {
  switch (state) {
    case PowerState::kNotReadyToSwitchOn: return 0x00;
    case PowerState::kSwitchOnDisabled: return 0x40;
    case PowerState::kReadyToSwitchOn: return 0x21;
    case PowerState::kSwitchedOn: return 0x23;
    case PowerState::kOperationEnabled: return 0x27;
    case PowerState::kQuickStopActive: return 0x07;
    case PowerState::kFaultReactionActive: return 0x0F;
    case PowerState::kFault: return 0x08;
    case PowerState::kUnknown: break;
  }
  return 0x00;
}

const char* toString(PowerState state) {
  switch (state) {
    case PowerState::kNotReadyToSwitchOn: return "not ready to switch on";
    case PowerState::kSwitchOnDisabled: return "switch on disabled";
    case PowerState::kReadyToSwitchOn: return "ready to switch on";
    case PowerState::kSwitchedOn: return "switched on";
    case PowerState::kOperationEnabled: return "operation enabled";
    case PowerState::kQuickStopActive: return "quick stop active";
    case PowerState::kFaultReactionActive: return "fault reaction active";
    case PowerState::kFault: return "fault";
    case PowerState::kUnknown: break;
  }
  return "unknown state";
}

const char* sdo::abortText(std::uint32_t code) {
  switch (code) {
    case 0x05030000: return "toggle bit not alternated";
    case kTimeout: return "SDO protocol timed out";
    case kBadCommand: return "client/server command specifier not valid or unknown";
    case 0x05040005: return "out of memory";
    case 0x06010000: return "unsupported access to an object";
    case kWriteOnly: return "attempt to read a write only object";
    case kReadOnly: return "attempt to write a read only object";
    case kNoObject: return "object does not exist in the object dictionary";
    case kCannotMap: return "object cannot be mapped to the PDO";
    case 0x06040042: return "the number and length of the objects to be mapped would exceed PDO length";
    case 0x06040043: return "general parameter incompatibility";
    case 0x06060000: return "access failed due to a hardware error";
    case kLengthMismatch: return "data type does not match, length of service parameter does not match";
    case 0x06070012: return "data type does not match, length of service parameter too high";
    case 0x06070013: return "data type does not match, length of service parameter too low";
    case kNoSubIndex: return "sub-index does not exist";
    case kInvalidValue: return "invalid value for parameter";
    case 0x06090031: return "value of parameter written too high";
    case 0x06090032: return "value of parameter written too low";
    case kGeneralError: return "general error";
    case 0x08000020: return "data cannot be transferred or stored to the application";
    case 0x08000021: return "data cannot be transferred or stored because of local control";
    case kRefusedInState: return "data cannot be transferred or stored because of the present device state";
    default: break;
  }
  return "unknown abort code";
}

namespace {

can::Frame sdoFrame(std::uint32_t id, const Sdo& s) {
  can::Frame f = frame(id, 8);
  std::uint8_t command = 0;
  std::uint32_t value = 0;
  const std::uint8_t size = s.size >= 1 && s.size <= 4 ? s.size : 4;
  switch (s.kind) {
    case SdoKind::kDownloadRequest:
      command = static_cast<std::uint8_t>(0x23 | ((4 - size) << 2));
      value = s.value & sizeMask(size);
      break;
    case SdoKind::kDownloadResponse: command = 0x60; break;
    case SdoKind::kUploadRequest: command = 0x40; break;
    case SdoKind::kUploadResponse:
      command = static_cast<std::uint8_t>(0x43 | ((4 - size) << 2));
      value = s.value & sizeMask(size);
      break;
    case SdoKind::kAbort:
      command = 0x80;
      value = s.value;
      break;
  }
  f.data[0] = command;
  putU16(f, 1, s.index);
  f.data[3] = s.sub;
  putU32(f, 4, value);
  return f;
}

}  // namespace

can::Frame sdoRequest(std::uint8_t node, const Sdo& s) { return sdoFrame(kSdoRequestBase + node, s); }
can::Frame sdoResponse(std::uint8_t node, const Sdo& s) { return sdoFrame(kSdoResponseBase + node, s); }

bool parseSdo(const can::Frame& f, bool request, Sdo& s) {
  if (f.dlc != 8) return false;
  const std::uint8_t command = f.data[0];
  Sdo out;
  out.index = getU16(f, 1);
  out.sub = f.data[3];
  const std::uint32_t raw = getU32(f, 4);
  if (command == 0x80) {
    out.kind = SdoKind::kAbort;
    out.value = raw;
  } else if (request && command == 0x40) {
    out.kind = SdoKind::kUploadRequest;
  } else if (!request && command == 0x60) {
    out.kind = SdoKind::kDownloadResponse;
  } else if ((command & 0xE2) == (request ? 0x22 : 0x42)) {  // expedited (e = 1)
    out.kind = request ? SdoKind::kDownloadRequest : SdoKind::kUploadResponse;
    const bool size_indicated = (command & 0x01) != 0;
    out.size = size_indicated ? static_cast<std::uint8_t>(4 - ((command >> 2) & 0x03)) : 4;
    out.value = raw & sizeMask(out.size);
  } else {
    return false;  // segmented or block transfers, or nonsense
  }
  s = out;
  return true;
}

bool parseSdoAddress(const can::Frame& f, std::uint16_t& index, std::uint8_t& sub) {
  if (f.dlc != 8) return false;
  index = getU16(f, 1);
  sub = f.data[3];
  return true;
}

can::Frame nmt(NmtCommand command, std::uint8_t node) {
  can::Frame f = frame(kNmtId, 2);
  f.data[0] = static_cast<std::uint8_t>(command);
  f.data[1] = node;
  return f;
}

can::Frame heartbeat(std::uint8_t node, NmtState state) {
  can::Frame f = frame(kHeartbeatBase + node, 1);
  f.data[0] = static_cast<std::uint8_t>(state);
  return f;
}

can::Frame sync() { return frame(kSyncId, 0); }

can::Frame emcy(std::uint8_t node, std::uint16_t code, std::uint8_t error_register) {
  can::Frame f = frame(kEmcyBase + node, 8);
  putU16(f, 0, code);
  f.data[2] = error_register;
  return f;
}

can::Frame rpdo1(std::uint8_t node, std::uint16_t controlword, std::int32_t target_velocity) {
  can::Frame f = frame(kRpdo1Base + node, 6);
  putU16(f, 0, controlword);
  putU32(f, 2, static_cast<std::uint32_t>(target_velocity));
  return f;
}

can::Frame tpdo1(std::uint8_t node, std::uint16_t statusword, std::int32_t velocity_actual) {
  can::Frame f = frame(kTpdo1Base + node, 6);
  putU16(f, 0, statusword);
  putU32(f, 2, static_cast<std::uint32_t>(velocity_actual));
  return f;
}

can::Frame tpdo2(std::uint8_t node, std::int32_t position_actual) {
  can::Frame f = frame(kTpdo2Base + node, 4);
  putU32(f, 0, static_cast<std::uint32_t>(position_actual));
  return f;
}

bool parseRpdo1(const can::Frame& f, std::uint16_t& controlword, std::int32_t& target_velocity) {
  if (f.dlc != 6) return false;
  controlword = getU16(f, 0);
  target_velocity = static_cast<std::int32_t>(getU32(f, 2));
  return true;
}

bool parseTpdo1(const can::Frame& f, std::uint16_t& statusword, std::int32_t& velocity_actual) {
  if (f.dlc != 6) return false;
  statusword = getU16(f, 0);
  velocity_actual = static_cast<std::int32_t>(getU32(f, 2));
  return true;
}

bool parseTpdo2(const can::Frame& f, std::int32_t& position_actual) {
  if (f.dlc != 4) return false;
  position_actual = static_cast<std::int32_t>(getU32(f, 0));
  return true;
}

bool parseEmcy(const can::Frame& f, std::uint16_t& code, std::uint8_t& error_register) {
  if (f.dlc != 8) return false;
  code = getU16(f, 0);
  error_register = f.data[2];
  return true;
}

int pdoLength(std::span<const std::uint8_t> bits) {
  if (bits.size() > 8) return -1;
  int total = 0;
  for (const std::uint8_t b : bits) {
    if (b != 8 && b != 16 && b != 32) return -1;
    total += b;
  }
  return total <= 64 ? total / 8 : -1;
}

can::Frame pdo(std::uint32_t cob_id, std::span<const std::uint8_t> bits,
               std::span<const std::uint32_t> values) {
  const int length = pdoLength(bits);
  if (length < 0 || values.size() < bits.size()) return frame(cob_id, 0);
  can::Frame f = frame(cob_id, static_cast<std::uint8_t>(length));
  int at = 0;
  for (std::size_t i = 0; i < bits.size(); ++i) {
    for (int k = 0; k < bits[i] / 8; ++k, ++at) {
      f.data[std::size_t(at)] = static_cast<std::uint8_t>(values[i] >> (8 * k));
    }
  }
  return f;
}

bool parsePdo(const can::Frame& f, std::span<const std::uint8_t> bits,
              std::span<std::uint32_t> values) {
  const int length = pdoLength(bits);
  if (length < 0 || values.size() < bits.size() || f.dlc != length) return false;
  int at = 0;
  for (std::size_t i = 0; i < bits.size(); ++i) {
    std::uint32_t v = 0;
    for (int k = 0; k < bits[i] / 8; ++k, ++at) {
      v |= std::uint32_t{f.data[std::size_t(at)]} << (8 * k);
    }
    values[i] = v;
  }
  return true;
}

std::uint8_t nodeOf(const can::Frame& f, std::uint32_t base) {
  return f.id > base && f.id <= base + 127 ? static_cast<std::uint8_t>(f.id - base) : 0;
}

}  // namespace teleloco::canopen
