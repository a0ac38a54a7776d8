#include "sim_hal/devices/cia402_drives.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>

#include "sim_hal/world/world.h"

namespace teleloco::sim {
namespace {

using canopen::NmtState;
using canopen::PowerState;
namespace od = canopen::od;
namespace sdo = canopen::sdo;

constexpr std::uint32_t kDeviceTypeValue = 0x00020192;            // CiA 402, servo drive
constexpr std::uint32_t kSupportedModes = (1u << 2) | (1u << 8);  // pv, csv
constexpr std::uint32_t kPdoLengthExceeded = 0x06040042;
constexpr std::uint32_t kCanIdMask = 0x7FF;
constexpr std::uint8_t kErrGeneric = 0x01;
constexpr std::uint8_t kErrCommunication = 0x10;
constexpr std::uint16_t kEmcyNoError = 0x0000;
constexpr std::uint16_t kEmcyCommunication = 0x8100;  // NMT stop / reset while enabled
constexpr std::uint16_t kEmcyHeartbeat = 0x8130;
constexpr std::uint16_t kStatusVoltageEnabled = 1u << 4;
constexpr std::uint16_t kStatusRemote = 1u << 9;
constexpr std::uint16_t kStatusTargetReached = 1u << 10;
constexpr std::uint16_t kControlHalt = 1u << 8;
constexpr std::uint16_t kControlFaultReset = 1u << 7;

struct Info {
  std::uint8_t size = 0;
  bool writable = false;
};

/// The object dictionary's shape: 0 and the entry's size and access, or the abort code.
std::uint32_t lookup(std::uint16_t index, std::uint8_t sub, Info& info) {
  const auto var = [&](std::uint8_t size, bool writable) -> std::uint32_t {
    if (sub != 0) return sdo::kNoSubIndex;
    info = {size, writable};
    return 0;
  };
  const auto entry = [&](std::uint8_t size, bool writable) -> std::uint32_t {
    info = {size, writable};
    return 0;
  };
  switch (index) {
    case od::kDeviceType: return var(4, false);
    case od::kErrorRegister: return var(1, false);
    case od::kConsumerHeartbeat:
      if (sub == 0) return entry(1, false);
      return sub == 1 ? entry(4, true) : sdo::kNoSubIndex;
    case od::kProducerHeartbeat: return var(2, true);
    case od::kRpdo1Communication:
    case od::kTpdo1Communication:
    case od::kTpdo2Communication:
      switch (sub) {
        case 0: return entry(1, false);
        case 1: return entry(4, true);
        case 2: return entry(1, true);
        case 5: return entry(2, true);
        default: return sdo::kNoSubIndex;
      }
    case od::kRpdo1Mapping:
    case od::kTpdo1Mapping:
    case od::kTpdo2Mapping:
      if (sub == 0) return entry(1, true);
      return sub <= 8 ? entry(4, true) : sdo::kNoSubIndex;
    case od::kAbortConnectionOption: return var(2, true);
    case od::kErrorCode: return var(2, false);
    case od::kControlword: return var(2, true);
    case od::kStatusword: return var(2, false);
    case od::kQuickStopOption: return var(2, true);
    case od::kModesOfOperation: return var(1, true);
    case od::kModesOfOperationDisplay: return var(1, false);
    case od::kPositionActual: return var(4, false);
    case od::kVelocityActual: return var(4, false);
    case od::kProfileAcceleration:
    case od::kProfileDeceleration:
    case od::kQuickStopDeceleration: return var(4, true);
    case od::kInterpolationPeriod:
      if (sub == 0) return entry(1, false);
      return sub <= 2 ? entry(1, true) : sdo::kNoSubIndex;
    case od::kTargetVelocity: return var(4, true);
    case 0x6502: return var(4, false);  // supported drive modes
    default: return sdo::kNoObject;
  }
}

/// What a PDO may carry: 0x6040 and 0x60FF into the drive, 0x6041, 0x606C, 0x6064 out of it.
bool mappable(bool rpdo, std::uint32_t entry) {
  const auto index = static_cast<std::uint16_t>(entry >> 16);
  const auto sub = static_cast<std::uint8_t>(entry >> 8);
  const auto bits = static_cast<std::uint8_t>(entry);
  if (sub != 0) return false;
  if (rpdo) {
    return (index == od::kControlword && bits == 16) ||
           (index == od::kTargetVelocity && bits == 32);
  }
  return (index == od::kStatusword && bits == 16) || (index == od::kVelocityActual && bits == 32) ||
         (index == od::kPositionActual && bits == 32);
}

std::int32_t toI32(double v) {
  if (!std::isfinite(v)) return 0;
  const double r = std::round(v);
  if (r >= static_cast<double>(std::numeric_limits<std::int32_t>::max())) {
    return std::numeric_limits<std::int32_t>::max();
  }
  if (r <= static_cast<double>(std::numeric_limits<std::int32_t>::min())) {
    return std::numeric_limits<std::int32_t>::min();
  }
  return static_cast<std::int32_t>(r);
}

/// An encoder counter: wraps modulo 2^32.
std::int32_t wrapI32(double v) {
  if (!std::isfinite(v) || std::fabs(v) > 9.0e18) return 0;
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(std::llround(v)));
}

std::uint32_t raw(std::int32_t v) { return static_cast<std::uint32_t>(v); }

/// The drive's own ramp: `decel` while |v| falls (never through zero in one go), `accel` while
/// it grows.
double ramp(double v, double target, double accel, double decel, double dt) {
  if (v == target) return v;
  const bool slowing = (v > 0.0 && target < v) || (v < 0.0 && target > v);
  if (slowing) {
    const double stop = (v > 0.0) == (target > 0.0) && target != 0.0 ? target : 0.0;
    return v > 0.0 ? std::max(stop, v - decel * dt) : std::min(stop, v + decel * dt);
  }
  return target > v ? std::min(target, v + accel * dt) : std::max(target, v - accel * dt);
}

std::uint8_t errorClass(std::uint16_t code) {
  switch (code >> 12) {
    case 0x2: return 0x02;  // current
    case 0x3: return 0x04;  // voltage
    case 0x4: return 0x08;  // temperature
    case 0x8: return (code >> 8) == 0x81 || (code >> 8) == 0x82 ? kErrCommunication : 0;
    case 0xF: return (code >> 8) == 0xFF ? 0x80 : 0;  // manufacturer
    default: return 0;
  }
}

hal::Nanoseconds ms(std::uint32_t v) {
  return static_cast<hal::Nanoseconds>(v) * hal::kMillisecond;
}

void check(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("Cia402Settings: " + what);
}

}  // namespace

// --- plants ---

void WorldWheels::command(const std::array<double, 4>& speed) {
  world_.setWheelCommand(WheelSpeeds(speed[0], speed[1], speed[2], speed[3]));
}

std::array<double, 4> WorldWheels::speeds() const {
  const WheelSpeeds& w = world_.wheelSpeeds();
  return {w(0), w(1), w(2), w(3)};
}

// --- construction, observation, injection ---

Cia402Drives::Cia402Drives(can::Transport& bus, WheelPlant& wheels, Cia402Settings settings)
    : bus_(bus), wheels_(wheels), settings_(settings) {
  for (std::size_t i = 0; i < settings_.nodes.size(); ++i) {
    const int id = settings_.nodes[i];
    check(id >= 1 && id <= 127, "node id " + std::to_string(id) + " outside 1–127");
    for (std::size_t j = 0; j < i; ++j) {
      check(settings_.nodes[j] != id, "node id " + std::to_string(id) + " used twice");
    }
  }
  check(std::isfinite(settings_.gear_ratio) && settings_.gear_ratio > 0.0,
        "gear_ratio must be > 0");
  check(std::isfinite(settings_.encoder_counts_per_rev) && settings_.encoder_counts_per_rev > 0.0,
        "encoder_counts_per_rev must be > 0");
  check(settings_.boot_delay >= 0 && settings_.mode_switch_delay >= 0, "delays must be >= 0");
  check(std::isfinite(settings_.velocity_window) && settings_.velocity_window >= 0.0,
        "velocity_window must be >= 0");
  units_per_rad_s_ =
      settings_.gear_ratio * settings_.encoder_counts_per_rev / (2.0 * std::numbers::pi);
  for (std::size_t i = 0; i < nodes_.size(); ++i) nodes_[i].id = settings_.nodes[i];
}

canopen::PowerState Cia402Drives::powerState(int wheel) const {
  return nodes_.at(std::size_t(wheel)).power;
}
canopen::NmtState Cia402Drives::nmtState(int wheel) const {
  return nodes_.at(std::size_t(wheel)).nmt;
}
std::int8_t Cia402Drives::modeDisplay(int wheel) const {
  return nodes_.at(std::size_t(wheel)).mode_display;
}
double Cia402Drives::commandedSpeed(int wheel) const {
  return nodes_.at(std::size_t(wheel)).command_units / units_per_rad_s_;
}
std::uint8_t Cia402Drives::errorRegister(int wheel) const {
  return errorRegisterOf(nodes_.at(std::size_t(wheel)));
}
const Cia402Drives::Counters& Cia402Drives::counters(int wheel) const {
  return nodes_.at(std::size_t(wheel)).counters;
}

void Cia402Drives::silence(int wheel, bool silent) {
  nodes_.at(std::size_t(wheel)).silent = silent;
}

void Cia402Drives::raiseFault(int wheel, std::uint16_t error_code) {
  Node& n = nodes_.at(std::size_t(wheel));
  enterFault(n, error_code, static_cast<std::uint8_t>(kErrGeneric | errorClass(error_code)));
  sendEmcy(n, error_code);
}

void Cia402Drives::dropTpdos(int wheel, int count) {
  nodes_.at(std::size_t(wheel)).drop_tpdos = std::max(0, count);
}

void Cia402Drives::delayTpdos(int wheel, hal::Nanoseconds delay) {
  nodes_.at(std::size_t(wheel)).tpdo_delay = std::max<hal::Nanoseconds>(0, delay);
}

void Cia402Drives::abortSdo(int wheel, std::uint16_t index, std::uint32_t code) {
  Node& n = nodes_.at(std::size_t(wheel));
  for (std::size_t i = 0; i < n.abort_index.size(); ++i) {
    if (n.abort_code[i] != 0 && n.abort_index[i] == index) {
      n.abort_code[i] = code;
      return;
    }
  }
  if (code == 0) return;
  for (std::size_t i = 0; i < n.abort_index.size(); ++i) {
    if (n.abort_code[i] == 0) {
      n.abort_index[i] = index;
      n.abort_code[i] = code;
      return;
    }
  }
  throw std::invalid_argument("abortSdo: more than kSdoAbortRules indices on one node");
}

void Cia402Drives::stopAnsweringSdoAfter(int wheel, int count) {
  nodes_.at(std::size_t(wheel)).sdo_answers_left = count < 0 ? -1 : count;
}

// --- resets and NMT ---

void Cia402Drives::resetCommunication(Node& n) {
  const auto defaults = [](Pdo& p, std::uint32_t cob_id, std::uint32_t a, std::uint32_t b,
                           std::uint8_t count) {
    p = Pdo{};
    p.cob_id = cob_id;
    p.count = count;
    p.map[0] = a;
    p.map[1] = b;
  };
  defaults(n.rpdo1, canopen::kRpdo1Base + n.id, od::mapping(od::kControlword, 0, 16),
           od::mapping(od::kTargetVelocity, 0, 32), 2);
  defaults(n.tpdo1, canopen::kTpdo1Base + n.id, od::mapping(od::kStatusword, 0, 16),
           od::mapping(od::kVelocityActual, 0, 32), 2);
  defaults(n.tpdo2, canopen::kTpdo2Base + n.id, od::mapping(od::kPositionActual, 0, 32), 0, 1);
  n.heartbeat_ms = 0;
  n.consumer = 0;
  n.supervision = Supervision::kOff;
  n.delayed_count = 0;
}

void Cia402Drives::resetApplication(Node& n) {
  n.abort_connection = kDefaultAbortConnectionOption;
  n.quick_stop_option = kDefaultQuickStopOption;
  n.mode = 0;
  n.mode_display = 0;
  n.mode_pending = false;
  n.controlword = 0;
  n.target = 0;
  n.acceleration = kDefaultAcceleration;
  n.deceleration = kDefaultAcceleration;
  n.quick_stop_deceleration = kDefaultQuickStopDeceleration;
  n.interpolation_period = 0;
  n.interpolation_index = -3;
  n.error_code = 0;
  n.fault_register = 0;
  n.comm_error = false;
  n.power = PowerState::kNotReadyToSwitchOn;
  n.command_units = 0.0;
  n.position_units = 0.0;
}

void Cia402Drives::reset(Node& n, bool application, hal::Nanoseconds now) {
  if (application) {
    resetApplication(n);
  } else if (n.power == PowerState::kOperationEnabled) {
    abortConnection(n, kEmcyCommunication);  // CiA 402: 0x6007 also acts on a reset communication
  }
  resetCommunication(n);
  n.nmt = NmtState::kBootUp;
  n.booting = true;
  n.boot_at = now + settings_.boot_delay;
}

void Cia402Drives::powerOn(hal::Nanoseconds now) {
  for (Node& n : nodes_) reset(n, true, now);
}

void Cia402Drives::setNmt(Node& n, NmtState state, hal::Nanoseconds now) {
  if (state == n.nmt) return;
  if (state == NmtState::kStopped && n.power == PowerState::kOperationEnabled) {
    abortConnection(n, kEmcyCommunication);  // CiA 402: 0x6007 also acts on NMT stopped
  }
  n.nmt = state;
  if (state == NmtState::kOperational) {
    for (Pdo* p : {&n.tpdo1, &n.tpdo2}) {
      p->next_event = now + ms(p->event_timer);
      p->sync_count = 0;
    }
  }
  n.rpdo1.pending = false;
  if (n.heartbeat_ms != 0) {  // a state change is announced at once (as CANopenNode does)
    send(n, canopen::heartbeat(n.id, n.nmt));
    n.next_heartbeat = now + ms(n.heartbeat_ms);
  }
}

void Cia402Drives::handleNmt(Node& n, const can::Frame& f, hal::Nanoseconds now) {
  if (f.dlc != 2) {
    ++n.counters.ignored;
    return;
  }
  if (f.data[1] != 0 && f.data[1] != n.id) return;
  switch (static_cast<canopen::NmtCommand>(f.data[0])) {
    case canopen::NmtCommand::kStart: setNmt(n, NmtState::kOperational, now); break;
    case canopen::NmtCommand::kStop: setNmt(n, NmtState::kStopped, now); break;
    case canopen::NmtCommand::kEnterPreOperational:
      setNmt(n, NmtState::kPreOperational, now);
      break;
    case canopen::NmtCommand::kResetNode: reset(n, true, now); break;
    case canopen::NmtCommand::kResetCommunication: reset(n, false, now); break;
    default: ++n.counters.ignored; break;
  }
}

// --- the cycle ---

void Cia402Drives::step(hal::Nanoseconds now) {
  if (!powered_) {
    powered_ = true;
    last_ = now;
    powerOn(now);
  }
  const double dt = now > last_ ? hal::toSeconds(now - last_) : 0.0;
  last_ = std::max(last_, now);

  std::array<double, 4> speed = wheels_.speeds();
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    nodes_[i].position_units += speed[i] * units_per_rad_s_ * dt;
    nodes_[i].velocity_actual = toI32(speed[i] * units_per_rad_s_);
  }

  for (Node& n : nodes_) runClock(n, now);
  can::Frame f;
  for (int i = 0; i < kMaxFramesPerStep && bus_.receive(f); ++i) {
    for (Node& n : nodes_) {
      if (!n.silent && !n.booting) handle(n, f, now);
    }
  }

  std::array<double, 4> command{};
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    runTimers(nodes_[i], now);
    runDrive(nodes_[i], dt);
    command[i] = nodes_[i].command_units / units_per_rad_s_;
  }
  wheels_.command(command);

  speed = wheels_.speeds();
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    Node& n = nodes_[i];
    n.velocity_actual = toI32(speed[i] * units_per_rad_s_);
    if (!n.booting && n.nmt == NmtState::kOperational) {
      for (Pdo* p : {&n.tpdo1, &n.tpdo2}) {
        if (!p->valid() || p->type < 0xFE || p->event_timer == 0 || now < p->next_event) continue;
        sendTpdo(n, *p, now);
        p->next_event += ms(p->event_timer);
        if (p->next_event <= now) p->next_event = now + ms(p->event_timer);
      }
    }
    flushDelayed(n, now);
  }
}

void Cia402Drives::handle(Node& n, const can::Frame& f, hal::Nanoseconds now) {
  const std::uint32_t producer = (n.consumer >> 16) & 0xFF;
  if (f.id == canopen::kNmtId) {
    handleNmt(n, f, now);
  } else if (f.id == canopen::kSyncId) {
    if (f.dlc != 0) {
      ++n.counters.ignored;
    } else {
      handleSync(n, now);
    }
  } else if (f.id == canopen::kSdoRequestBase + n.id) {
    handleSdo(n, f, now);
  } else if (n.supervision != Supervision::kOff && f.id == canopen::kHeartbeatBase + producer) {
    heartbeatReceived(n, f, now);
  } else if (n.rpdo1.valid() && f.id == (n.rpdo1.cob_id & kCanIdMask)) {
    handleRpdo(n, f);
  }
}

void Cia402Drives::runClock(Node& n, hal::Nanoseconds now) {
  if (n.booting && now >= n.boot_at) {
    n.booting = false;
    send(n, canopen::heartbeat(n.id, NmtState::kBootUp));
    n.nmt = NmtState::kPreOperational;
    if (n.power == PowerState::kNotReadyToSwitchOn) {
      n.power = PowerState::kSwitchOnDisabled;  // transition 1
    }
  }
  if (n.mode_pending && now >= n.mode_at) {
    n.mode_pending = false;
    n.mode_display = n.mode;
  }
}

void Cia402Drives::runTimers(Node& n, hal::Nanoseconds now) {
  if (n.booting) return;
  if (n.heartbeat_ms != 0 && now >= n.next_heartbeat) {
    send(n, canopen::heartbeat(n.id, n.nmt));
    n.next_heartbeat += ms(n.heartbeat_ms);
    if (n.next_heartbeat <= now) n.next_heartbeat = now + ms(n.heartbeat_ms);
  }
  if (n.supervision == Supervision::kActive && now - n.last_heartbeat > ms(n.consumer & 0xFFFF)) {
    n.supervision = Supervision::kTimedOut;
    ++n.counters.heartbeat_timeouts;
    n.comm_error = true;
    abortConnection(n, kEmcyHeartbeat);
    sendEmcy(n, kEmcyHeartbeat);
  }
}

void Cia402Drives::heartbeatReceived(Node& n, const can::Frame& f, hal::Nanoseconds now) {
  if (f.dlc != 1) {
    ++n.counters.ignored;
    return;
  }
  if (f.data[0] == static_cast<std::uint8_t>(NmtState::kBootUp)) {
    n.supervision = Supervision::kWaiting;  // the producer restarted: wait for its heartbeat
    return;
  }
  n.supervision = Supervision::kActive;
  n.last_heartbeat = now;
  if (n.comm_error) {  // the error is over (as CANopenNode): error reset EMCY
    n.comm_error = false;
    sendEmcy(n, kEmcyNoError);
  }
}

void Cia402Drives::runDrive(Node& n, double dt) {
  double& v = n.command_units;
  switch (n.power) {
    case PowerState::kOperationEnabled:
      if (n.mode_display == canopen::kModeProfileVelocity) {
        const double target =
            (n.controlword & kControlHalt) != 0 ? 0.0 : static_cast<double>(n.target);
        v = ramp(v, target, static_cast<double>(n.acceleration),
                 static_cast<double>(n.deceleration), dt);
      } else if (n.mode_display != canopen::kModeCyclicSynchronousVelocity) {
        v = 0.0;  // no mode selected: no motion (csv takes its target at the SYNC)
      }
      break;
    case PowerState::kQuickStopActive: {
      const int option = n.quick_stop_option;
      if (option == 1 || option == 5) {
        v = ramp(v, 0.0, 0.0, static_cast<double>(n.deceleration), dt);
      } else if (option == 2 || option == 6) {
        v = ramp(v, 0.0, 0.0, static_cast<double>(n.quick_stop_deceleration), dt);
      } else {
        v = 0.0;  // 3, 4, 7, 8: at the current / voltage limit, taken as at once
      }
      if (v == 0.0 && option >= 1 && option <= 4) setPower(n, PowerState::kSwitchOnDisabled);  // 12
      break;
    }
    case PowerState::kFaultReactionActive:
      v = ramp(v, 0.0, 0.0, static_cast<double>(n.quick_stop_deceleration), dt);
      if (v == 0.0) setPower(n, PowerState::kFault);  // 14
      break;
    default: v = 0.0; break;
  }
}

// --- CiA 402 power state machine ---

void Cia402Drives::setPower(Node& n, PowerState state) {
  if (state == PowerState::kQuickStopActive && n.power != state) ++n.counters.quick_stops;
  n.power = state;
}

void Cia402Drives::quickStop(Node& n) {
  if (n.quick_stop_option == 0) {  // disable drive function at once
    ++n.counters.quick_stops;
    setPower(n, PowerState::kSwitchOnDisabled);
  } else {
    setPower(n, PowerState::kQuickStopActive);  // 11
  }
}

void Cia402Drives::writeControlword(Node& n, std::uint16_t cw) {
  const bool rising = (cw & kControlFaultReset) != 0 && (n.controlword & kControlFaultReset) == 0;
  n.controlword = cw;
  if ((cw & kControlFaultReset) != 0) {  // no command other than the fault reset while bit 7 is set
    if (rising && n.power == PowerState::kFault) faultReset(n);  // 15
    return;
  }
  enum class Command { kDisableVoltage, kQuickStop, kShutdown, kSwitchOn, kEnableOperation };
  const Command c = (cw & 0x02) == 0   ? Command::kDisableVoltage    // 0 X X 0 X
                    : (cw & 0x04) == 0 ? Command::kQuickStop         // 0 X 0 1 X
                    : (cw & 0x01) == 0 ? Command::kShutdown          // 0 X 1 1 0
                    : (cw & 0x08) == 0 ? Command::kSwitchOn          // 0 0 1 1 1
                                       : Command::kEnableOperation;  // 0 1 1 1 1
  const bool off = c == Command::kDisableVoltage || c == Command::kQuickStop;
  switch (n.power) {
    case PowerState::kSwitchOnDisabled:
      if (c == Command::kShutdown) setPower(n, PowerState::kReadyToSwitchOn);  // 2
      break;
    case PowerState::kReadyToSwitchOn:
      if (off) setPower(n, PowerState::kSwitchOnDisabled);                             // 7
      if (c == Command::kSwitchOn) setPower(n, PowerState::kSwitchedOn);               // 3
      if (c == Command::kEnableOperation) setPower(n, PowerState::kOperationEnabled);  // 3 + 4
      break;
    case PowerState::kSwitchedOn:
      if (off) setPower(n, PowerState::kSwitchOnDisabled);                             // 10
      if (c == Command::kShutdown) setPower(n, PowerState::kReadyToSwitchOn);          // 6
      if (c == Command::kEnableOperation) setPower(n, PowerState::kOperationEnabled);  // 4
      break;
    case PowerState::kOperationEnabled:
      if (c == Command::kDisableVoltage) setPower(n, PowerState::kSwitchOnDisabled);  // 9
      if (c == Command::kQuickStop) quickStop(n);                                     // 11
      if (c == Command::kShutdown) setPower(n, PowerState::kReadyToSwitchOn);         // 8
      if (c == Command::kSwitchOn) setPower(n, PowerState::kSwitchedOn);              // 5
      break;
    case PowerState::kQuickStopActive:
      if (c == Command::kDisableVoltage) setPower(n, PowerState::kSwitchOnDisabled);  // 12
      if (c == Command::kEnableOperation && n.quick_stop_option >= 5) {
        setPower(n, PowerState::kOperationEnabled);  // 16 (only for the options that stay)
      }
      break;
    default: break;  // not ready, fault reaction active, fault
  }
}

void Cia402Drives::faultReset(Node& n) {
  setPower(n, PowerState::kSwitchOnDisabled);
  n.error_code = 0;
  n.fault_register = 0;
  n.comm_error = false;
  sendEmcy(n, kEmcyNoError);
}

void Cia402Drives::enterFault(Node& n, std::uint16_t code, std::uint8_t error_register) {
  n.error_code = code;
  n.fault_register = static_cast<std::uint8_t>(n.fault_register | error_register);
  if (n.power != PowerState::kFault) setPower(n, PowerState::kFaultReactionActive);  // 13
}

void Cia402Drives::abortConnection(Node& n, std::uint16_t code) {
  switch (n.abort_connection) {
    case 1: enterFault(n, code, kErrGeneric | kErrCommunication); break;
    case 2:  // disable voltage: 7, 9, 10, 12
      if (n.power == PowerState::kReadyToSwitchOn || n.power == PowerState::kSwitchedOn ||
          n.power == PowerState::kOperationEnabled || n.power == PowerState::kQuickStopActive) {
        setPower(n, PowerState::kSwitchOnDisabled);
      }
      break;
    case 3:  // quick stop: 11, or 7, 10
      if (n.power == PowerState::kOperationEnabled) {
        quickStop(n);
      } else if (n.power == PowerState::kReadyToSwitchOn || n.power == PowerState::kSwitchedOn) {
        setPower(n, PowerState::kSwitchOnDisabled);
      }
      break;
    default: break;
  }
}

bool Cia402Drives::targetReached(const Node& n) const {
  const double window = settings_.velocity_window * units_per_rad_s_;
  const auto actual = static_cast<double>(n.velocity_actual);
  if (n.power == PowerState::kOperationEnabled) {
    const bool halted =
        n.mode_display == canopen::kModeProfileVelocity && (n.controlword & kControlHalt) != 0;
    const double target = halted ? 0.0 : static_cast<double>(n.target);
    return std::fabs(actual - target) <= window;
  }
  if (n.power == PowerState::kQuickStopActive) {
    return n.command_units == 0.0 && std::fabs(actual) <= window;
  }
  return false;
}

std::uint16_t Cia402Drives::statusword(const Node& n) const {
  auto sw = static_cast<std::uint16_t>(canopen::statuswordOf(n.power) | kStatusRemote);
  switch (n.power) {
    case PowerState::kReadyToSwitchOn:
    case PowerState::kSwitchedOn:
    case PowerState::kOperationEnabled:
    case PowerState::kQuickStopActive:
    case PowerState::kFaultReactionActive:
      sw = static_cast<std::uint16_t>(sw | kStatusVoltageEnabled);
      break;
    default: break;
  }
  if (targetReached(n)) sw = static_cast<std::uint16_t>(sw | kStatusTargetReached);
  return sw;
}

std::uint8_t Cia402Drives::errorRegisterOf(const Node& n) const {
  return static_cast<std::uint8_t>(n.fault_register |
                                   (n.comm_error ? kErrGeneric | kErrCommunication : 0));
}

// --- PDOs and SYNC ---

std::uint32_t Cia402Drives::objectValue(const Node& n, std::uint32_t entry) const {
  switch (entry >> 16) {
    case od::kStatusword: return statusword(n);
    case od::kVelocityActual: return raw(n.velocity_actual);
    case od::kPositionActual: return raw(wrapI32(n.position_units));
    default: return 0;
  }
}

void Cia402Drives::handleSync(Node& n, hal::Nanoseconds now) {
  if (n.nmt != NmtState::kOperational) return;
  if (n.rpdo1.valid() && n.rpdo1.type <= 240 && n.rpdo1.pending) {
    n.rpdo1.pending = false;
    applyRpdo(n, n.rpdo1.pending_values);
  }
  if (n.power == PowerState::kOperationEnabled &&
      n.mode_display == canopen::kModeCyclicSynchronousVelocity) {
    n.command_units = static_cast<double>(n.target);
  }
  for (Pdo* p : {&n.tpdo1, &n.tpdo2}) {
    if (!p->valid() || p->type < 1 || p->type > 240) continue;
    if (++p->sync_count >= p->type) {
      p->sync_count = 0;
      sendTpdo(n, *p, now);
    }
  }
}

void Cia402Drives::handleRpdo(Node& n, const can::Frame& f) {
  if (n.nmt != NmtState::kOperational) {
    ++n.counters.ignored;
    return;
  }
  std::array<std::uint8_t, 8> bits{};
  for (std::size_t i = 0; i < n.rpdo1.count; ++i) {
    bits[i] = static_cast<std::uint8_t>(n.rpdo1.map[i]);
  }
  std::array<std::uint32_t, 8> values{};
  if (!canopen::parsePdo(f, std::span(bits.data(), n.rpdo1.count), values)) {
    ++n.counters.ignored;  // DLC not the mapped length
    return;
  }
  ++n.counters.rpdos;
  if (n.rpdo1.type >= 0xFE) {
    applyRpdo(n, values);
  } else {
    n.rpdo1.pending = true;  // the newest one is actuated at the next SYNC
    n.rpdo1.pending_values = values;
  }
}

void Cia402Drives::applyRpdo(Node& n, const std::array<std::uint32_t, 8>& values) {
  for (std::size_t i = 0; i < n.rpdo1.count; ++i) {
    const std::uint32_t index = n.rpdo1.map[i] >> 16;
    if (index == od::kControlword) writeControlword(n, static_cast<std::uint16_t>(values[i]));
    if (index == od::kTargetVelocity) n.target = static_cast<std::int32_t>(values[i]);
  }
}

void Cia402Drives::sendTpdo(Node& n, const Pdo& p, hal::Nanoseconds now) {
  if (n.drop_tpdos > 0) {
    --n.drop_tpdos;
    return;
  }
  std::array<std::uint8_t, 8> bits{};
  std::array<std::uint32_t, 8> values{};
  for (std::size_t i = 0; i < p.count; ++i) {
    bits[i] = static_cast<std::uint8_t>(p.map[i]);
    values[i] = objectValue(n, p.map[i]);
  }
  const can::Frame f = canopen::pdo(p.cob_id & kCanIdMask, std::span(bits.data(), p.count),
                                    std::span(values.data(), p.count));
  if (n.tpdo_delay == 0 && n.delayed_count == 0) {
    if (send(n, f)) ++n.counters.tpdos;
    return;
  }
  if (n.delayed_count == kDelayQueue) return;  // the late queue is full: lost
  Delayed& d = n.delayed[std::size_t((n.delayed_head + n.delayed_count) % kDelayQueue)];
  d.due = now + n.tpdo_delay;
  d.frame = f;
  ++n.delayed_count;
}

void Cia402Drives::flushDelayed(Node& n, hal::Nanoseconds now) {
  while (n.delayed_count > 0 && n.delayed[std::size_t(n.delayed_head)].due <= now) {
    if (send(n, n.delayed[std::size_t(n.delayed_head)].frame)) ++n.counters.tpdos;
    n.delayed_head = (n.delayed_head + 1) % kDelayQueue;
    --n.delayed_count;
  }
}

bool Cia402Drives::send(Node& n, const can::Frame& f) {
  if (n.silent) return false;
  return bus_.send(f) == can::SendResult::kOk;
}

void Cia402Drives::sendEmcy(Node& n, std::uint16_t code) {
  // EMCY is a pre-operational / operational service (CiA 301)
  if (n.booting || (n.nmt != NmtState::kPreOperational && n.nmt != NmtState::kOperational)) return;
  if (send(n, canopen::emcy(n.id, code, errorRegisterOf(n)))) ++n.counters.emcy_sent;
}

// --- SDO server ---

const Cia402Drives::Pdo& Cia402Drives::pdoFor(const Node& n, std::uint16_t index) {
  switch (index) {
    case od::kRpdo1Communication:
    case od::kRpdo1Mapping: return n.rpdo1;
    case od::kTpdo1Communication:
    case od::kTpdo1Mapping: return n.tpdo1;
    default: return n.tpdo2;
  }
}

Cia402Drives::Pdo& Cia402Drives::pdoFor(Node& n, std::uint16_t index) {
  return const_cast<Pdo&>(pdoFor(static_cast<const Node&>(n), index));  // n is not const
}

void Cia402Drives::handleSdo(Node& n, const can::Frame& f, hal::Nanoseconds now) {
  if (f.dlc != 8 || n.nmt == NmtState::kStopped) {  // no SDO in stopped (CiA 301)
    ++n.counters.ignored;
    return;
  }
  if (n.sdo_answers_left == 0) return;
  if (n.sdo_answers_left > 0) --n.sdo_answers_left;

  canopen::Sdo request;
  canopen::Sdo answer;
  std::uint32_t code = 0;
  if (!canopen::parseSdo(f, true, request)) {
    (void)canopen::parseSdoAddress(f, answer.index, answer.sub);
    code = sdo::kBadCommand;  // segmented, block or unknown: expedited only
  } else {
    if (request.kind == canopen::SdoKind::kAbort) return;  // nothing in progress to abort
    answer.index = request.index;
    answer.sub = request.sub;
    for (std::size_t i = 0; i < n.abort_index.size(); ++i) {
      if (n.abort_code[i] != 0 && n.abort_index[i] == request.index) code = n.abort_code[i];
    }
    if (code == 0 && request.kind == canopen::SdoKind::kUploadRequest) {
      code = read(n, request.index, request.sub, answer.value, answer.size);
      answer.kind = canopen::SdoKind::kUploadResponse;
    } else if (code == 0) {
      code = write(n, request.index, request.sub, request.value, request.size, now);
      answer.kind = canopen::SdoKind::kDownloadResponse;
    }
  }
  if (code != 0) {
    answer.kind = canopen::SdoKind::kAbort;
    answer.value = code;
    ++n.counters.sdo_aborts;
  }
  send(n, canopen::sdoResponse(n.id, answer));
}

std::uint32_t Cia402Drives::read(const Node& n, std::uint16_t index, std::uint8_t sub,
                                 std::uint32_t& value, std::uint8_t& size) const {
  Info info;
  if (const std::uint32_t code = lookup(index, sub, info); code != 0) return code;
  size = info.size;
  switch (index) {
    case od::kDeviceType: value = kDeviceTypeValue; break;
    case od::kErrorRegister: value = errorRegisterOf(n); break;
    case od::kConsumerHeartbeat: value = sub == 0 ? 1 : n.consumer; break;
    case od::kProducerHeartbeat: value = n.heartbeat_ms; break;
    case od::kRpdo1Communication:
    case od::kTpdo1Communication:
    case od::kTpdo2Communication: {
      const Pdo& p = pdoFor(n, index);
      value = sub == 0 ? 5u : sub == 1 ? p.cob_id : sub == 2 ? p.type : p.event_timer;
      break;
    }
    case od::kRpdo1Mapping:
    case od::kTpdo1Mapping:
    case od::kTpdo2Mapping: {
      const Pdo& p = pdoFor(n, index);
      value = sub == 0 ? p.count : p.map[std::size_t(sub - 1)];
      break;
    }
    case od::kAbortConnectionOption: value = raw(n.abort_connection); break;
    case od::kErrorCode: value = n.error_code; break;
    case od::kControlword: value = n.controlword; break;
    case od::kStatusword: value = statusword(n); break;
    case od::kQuickStopOption: value = raw(n.quick_stop_option); break;
    case od::kModesOfOperation: value = raw(n.mode); break;
    case od::kModesOfOperationDisplay: value = raw(n.mode_display); break;
    case od::kPositionActual: value = raw(wrapI32(n.position_units)); break;
    case od::kVelocityActual: value = raw(n.velocity_actual); break;
    case od::kProfileAcceleration: value = n.acceleration; break;
    case od::kProfileDeceleration: value = n.deceleration; break;
    case od::kQuickStopDeceleration: value = n.quick_stop_deceleration; break;
    case od::kInterpolationPeriod:
      value = sub == 0 ? 2u : sub == 1 ? n.interpolation_period : raw(n.interpolation_index);
      break;
    case od::kTargetVelocity: value = raw(n.target); break;
    default: value = kSupportedModes; break;  // 0x6502
  }
  return 0;
}

std::uint32_t Cia402Drives::write(Node& n, std::uint16_t index, std::uint8_t sub,
                                  std::uint32_t value, std::uint8_t size, hal::Nanoseconds now) {
  Info info;
  if (const std::uint32_t code = lookup(index, sub, info); code != 0) return code;
  if (!info.writable) return sdo::kReadOnly;
  if (size != info.size) return sdo::kLengthMismatch;
  const auto i16 = static_cast<std::int16_t>(static_cast<std::uint16_t>(value));
  const auto i8 = static_cast<std::int8_t>(static_cast<std::uint8_t>(value));
  switch (index) {
    case od::kConsumerHeartbeat:
      if ((value >> 24) != 0) return sdo::kInvalidValue;  // bits 31–24 reserved
      n.consumer = value;
      n.supervision = ((value >> 16) & 0xFF) != 0 && (value & 0xFFFF) != 0 ? Supervision::kWaiting
                                                                           : Supervision::kOff;
      return 0;
    case od::kProducerHeartbeat:
      n.heartbeat_ms = static_cast<std::uint16_t>(value);
      n.next_heartbeat = now + ms(n.heartbeat_ms);
      return 0;
    case od::kRpdo1Communication:
    case od::kTpdo1Communication:
    case od::kTpdo2Communication:
    case od::kRpdo1Mapping:
    case od::kTpdo1Mapping:
    case od::kTpdo2Mapping: {
      const bool mapping =
          index == od::kRpdo1Mapping || index == od::kTpdo1Mapping || index == od::kTpdo2Mapping;
      return writePdo(pdoFor(n, index), index < od::kTpdo1Communication, mapping, sub, value, now);
    }
    case od::kAbortConnectionOption:
      if (i16 < 0 || i16 > 3) return sdo::kInvalidValue;
      n.abort_connection = i16;
      return 0;
    case od::kControlword: writeControlword(n, static_cast<std::uint16_t>(value)); return 0;
    case od::kQuickStopOption:
      if (i16 < 0 || i16 > 8) return sdo::kInvalidValue;
      n.quick_stop_option = i16;
      return 0;
    case od::kModesOfOperation:
      if (i8 != canopen::kModeProfileVelocity && i8 != canopen::kModeCyclicSynchronousVelocity) {
        return sdo::kInvalidValue;
      }
      n.mode = i8;
      n.mode_pending = true;
      n.mode_at = now + settings_.mode_switch_delay;
      return 0;
    case od::kProfileAcceleration: n.acceleration = value; return 0;
    case od::kProfileDeceleration: n.deceleration = value; return 0;
    case od::kQuickStopDeceleration: n.quick_stop_deceleration = value; return 0;
    case od::kInterpolationPeriod:
      if (sub == 1) n.interpolation_period = static_cast<std::uint8_t>(value);
      if (sub == 2) n.interpolation_index = i8;
      return 0;
    case od::kTargetVelocity: n.target = static_cast<std::int32_t>(value); return 0;
    default: return sdo::kReadOnly;
  }
}

std::uint32_t Cia402Drives::writePdo(Pdo& p, bool rpdo, bool mapping, std::uint8_t sub,
                                     std::uint32_t value, hal::Nanoseconds now) {
  if (!mapping) {
    if (sub == 1) {
      // 11-bit identifiers only (bit 29 clear, bits 28–11 zero), never 0
      if ((value & 0x3FFFF800u) != 0 || (value & kCanIdMask) == 0) return sdo::kInvalidValue;
      const bool valid_next = (value & od::kPdoInvalid) == 0;
      // CiA 301: bits 0–29 may not change while the PDO exists
      if (p.valid() && valid_next && (value & 0x3FFFFFFFu) != (p.cob_id & 0x3FFFFFFFu)) {
        return sdo::kInvalidValue;
      }
      if (!p.valid() && valid_next) {
        p.next_event = now + ms(p.event_timer);
        p.sync_count = 0;
        p.pending = false;
      }
      p.cob_id = value;
      return 0;
    }
    if (sub == 2) {
      // RPDO: 0–240 at the next SYNC, 254/255 at once; TPDO: every n-th SYNC, 254/255 timed
      const bool ok =
          rpdo ? (value <= 240 || value >= 0xFE) : ((value >= 1 && value <= 240) || value >= 0xFE);
      if (!ok) return sdo::kInvalidValue;
      p.type = static_cast<std::uint8_t>(value);
      p.sync_count = 0;
      return 0;
    }
    p.event_timer = static_cast<std::uint16_t>(value);  // sub 5
    p.next_event = now + ms(p.event_timer);
    return 0;
  }
  if (p.valid()) return sdo::kRefusedInState;
  if (sub == 0) {
    if (value > 8) return kPdoLengthExceeded;
    int bits = 0;
    for (std::size_t i = 0; i < value; ++i) {
      if (!mappable(rpdo, p.map[i])) return sdo::kCannotMap;
      bits += static_cast<std::uint8_t>(p.map[i]);
    }
    if (bits > 64) return kPdoLengthExceeded;
    p.count = static_cast<std::uint8_t>(value);
    return 0;
  }
  if (p.count != 0) return sdo::kRefusedInState;
  if (!mappable(rpdo, value)) return sdo::kCannotMap;
  p.map[std::size_t(sub - 1)] = value;
  return 0;
}

}  // namespace teleloco::sim
