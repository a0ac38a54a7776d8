#include "hal/linux/cia402_base.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace teleloco::hal {
namespace {

namespace co = canopen;
namespace od = canopen::od;

constexpr int kMaxFramesPerRead = 64;  // the per-tick bound: a cycle brings 8 TPDOs and a few heartbeats

double toMs(Nanoseconds t) { return static_cast<double>(t) / static_cast<double>(kMillisecond); }

std::uint32_t msField(Nanoseconds t) { return static_cast<std::uint32_t>(t / kMillisecond); }

void requireRange(const char* field, double value, double low, double high, const char* unit) {
  if (!(value >= low && value <= high)) {
    throw std::invalid_argument("base setting " + std::string(field) + " = " + std::to_string(value) + " " +
                                unit + " is outside [" + std::to_string(low) + ", " + std::to_string(high) + "]");
  }
}

bool isCsv(const Cia402BaseSettings& s) { return s.mode == co::kModeCyclicSynchronousVelocity; }

}  // namespace

const char* toString(BaseFault fault) {
  switch (fault) {
    case BaseFault::kNone: return "none";
    case BaseFault::kHeartbeatLost: return "heartbeat lost";
    case BaseFault::kNotOperational: return "NMT state not operational";
    case BaseFault::kEmergency: return "emergency (EMCY)";
    case BaseFault::kDriveFault: return "drive in fault";
    case BaseFault::kNotEnabled: return "drive left operation enabled";
    case BaseFault::kStaleFeedback: return "no TPDO within the stale timeout";
    case BaseFault::kBusOff: return "bus off";
    case BaseFault::kErrorPassive: return "error passive";
    case BaseFault::kBadCommand: return "non-finite wheel speed commanded";
  }
  return "?";
}

void validate(const Cia402BaseSettings& s) {
  for (std::size_t i = 0; i < s.nodes.size(); ++i) {
    requireRange("nodes[i]", s.nodes[i], 1, 127, "");
    for (std::size_t j = 0; j < i; ++j) {
      if (s.nodes[i] == s.nodes[j]) throw std::invalid_argument("base setting nodes: node " + std::to_string(s.nodes[i]) + " appears twice");
    }
    if (s.nodes[i] == s.controller_node) throw std::invalid_argument("base setting controller_node equals a drive's node id");
  }
  requireRange("controller_node", s.controller_node, 1, 127, "");
  if (s.mode != co::kModeProfileVelocity && s.mode != co::kModeCyclicSynchronousVelocity) {
    throw std::invalid_argument("base setting mode = " + std::to_string(s.mode) +
                                " is neither 3 (profile velocity) nor 9 (cyclic synchronous velocity)");
  }
  requireRange("cycle", toMs(s.cycle), 1, 100, "ms");
  requireRange("bit_rate", s.bit_rate, 10e3, 1e6, "bit/s");
  requireRange("max_bus_load", s.max_bus_load, 0.05, 0.9, "");
  requireRange("gear_ratio", s.gear_ratio, 0.01, 1000, "");
  requireRange("encoder_counts_per_rev", s.encoder_counts_per_rev, 1, 1e7, "counts");
  requireRange("wheel_acceleration", s.wheel_acceleration, 0.1, 1000, "rad/s²");
  requireRange("quick_stop_deceleration", s.quick_stop_deceleration, 0.1, 1000, "rad/s²");
  requireRange("quick_stop_option", s.quick_stop_option, 0, 8, "");
  requireRange("max_wheel_speed", s.max_wheel_speed, 0.1, 200, "rad/s");
  requireRange("drive_heartbeat", toMs(s.drive_heartbeat), 1, 10000, "ms");
  requireRange("controller_heartbeat", toMs(s.controller_heartbeat), 1, 10000, "ms");
  requireRange("consumer_time", toMs(s.consumer_time), 1, 65535, "ms");
  if (s.consumer_time < 2 * s.controller_heartbeat) {
    throw std::invalid_argument("base setting consumer_time must be at least twice controller_heartbeat");
  }
  requireRange("heartbeat_timeout", toMs(s.heartbeat_timeout), toMs(s.drive_heartbeat) * 1.5, 60000, "ms");
  requireRange("stale_timeout", toMs(s.stale_timeout), toMs(s.cycle) * 2, 10000, "ms");
  requireRange("boot_timeout", toMs(s.boot_timeout), 10, 60000, "ms");
  requireRange("sdo_timeout", toMs(s.sdo_timeout), 1, 10000, "ms");
  requireRange("state_timeout", toMs(s.state_timeout), 1, 10000, "ms");
  // The largest velocity must fit the drive's i32 units.
  const double units = s.max_wheel_speed * s.gear_ratio * s.encoder_counts_per_rev / (2 * std::numbers::pi);
  if (units > std::numeric_limits<std::int32_t>::max()) {
    throw std::invalid_argument("base settings: max_wheel_speed × gear_ratio × encoder_counts_per_rev overflows the drive's velocity units");
  }
}

double busLoad(const Cia402BaseSettings& s) {
  const double per_cycle = kWheels * (co::worstCaseFrameBits(6) + co::worstCaseFrameBits(6) + co::worstCaseFrameBits(4)) +
                           (isCsv(s) ? co::worstCaseFrameBits(0) : 0);
  const double heartbeat_bits_per_s = co::worstCaseFrameBits(1) * (kWheels / toSeconds(s.drive_heartbeat) +
                                                                    1.0 / toSeconds(s.controller_heartbeat));
  return (per_cycle / toSeconds(s.cycle) + heartbeat_bits_per_s) / s.bit_rate;
}

Cia402Base::Cia402Base(Cia402BaseSettings settings, can::Transport& bus, Clock& clock)
    : settings_(std::move(settings)), bus_(bus), clock_(clock) {
  validate(settings_);
  const double load = busLoad(settings_);
  if (load > settings_.max_bus_load) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "%s: the bus load would be %.0f %% of %.0f kbit/s at a %.1f ms cycle, above the %.0f %% allowed",
                  settings_.name.c_str(), 100 * load, settings_.bit_rate / 1e3, toMs(settings_.cycle),
                  100 * settings_.max_bus_load);
    throw std::invalid_argument(text);
  }
  units_per_rad_ = settings_.gear_ratio * settings_.encoder_counts_per_rev / (2 * std::numbers::pi);
}

// ---------------------------------------------------------------------------------- the bus

void Cia402Base::send(const can::Frame& frame) {
  switch (bus_.send(frame)) {
    case can::SendResult::kOk: ++counters_.frames_sent; break;
    case can::SendResult::kQueueFull: ++counters_.queue_full; break;
    case can::SendResult::kError: ++counters_.send_errors; break;
  }
}

void Cia402Base::pump(Nanoseconds now) {
  can::Frame frame;
  for (int i = 0; i < kMaxFramesPerRead && bus_.receive(frame); ++i) handle(frame, now);
  heartbeatIfDue(now);
}

void Cia402Base::handle(const can::Frame& f, Nanoseconds now) {
  ++counters_.frames_received;
  for (int w = 0; w < kWheels; ++w) {
    const std::uint8_t node = settings_.nodes[std::size_t(w)];
    DriveDiagnostics& d = drives_[std::size_t(w)];
    if (f.id == co::kTpdo1Base + node) {
      std::uint16_t sw = 0;
      std::int32_t velocity = 0;
      if (!co::parseTpdo1(f, sw, velocity)) {
        ++counters_.malformed;
        return;
      }
      d.statusword = sw;
      d.velocity_units = velocity;
      d.last_tpdo = now;
      ++counters_.tpdos;
      return;
    }
    if (f.id == co::kTpdo2Base + node) {
      if (!co::parseTpdo2(f, d.position_units)) ++counters_.malformed;
      return;
    }
    if (f.id == co::kHeartbeatBase + node) {
      if (f.dlc != 1) {
        ++counters_.malformed;
        return;
      }
      d.nmt = static_cast<co::NmtState>(f.data[0]);
      d.last_heartbeat = now;
      ++counters_.heartbeats;
      if (d.nmt == co::NmtState::kBootUp) booted_[std::size_t(w)] = true;
      return;
    }
    if (f.id == co::kEmcyBase + node) {
      std::uint16_t code = 0;
      std::uint8_t reg = 0;
      if (!co::parseEmcy(f, code, reg)) {
        ++counters_.malformed;
        return;
      }
      ++counters_.emcys;
      if (code == 0) return;  // "error reset / no error": an earlier one was cleared
      d.emcy_code = code;
      d.emcy_register = reg;
      if (lifecycle_.active() && fault_ == BaseFault::kNone) latch(BaseFault::kEmergency, w);
      return;
    }
    if (f.id == co::kSdoResponseBase + node) {
      canopen::Sdo reply;
      if (w != sdo_wheel_) {
        ++counters_.unexpected;
      } else if (!co::parseSdo(f, false, reply)) {
        ++counters_.malformed;
      } else {
        sdo_reply_ = reply;
        sdo_answered_ = true;
      }
      return;
    }
  }
  ++counters_.unexpected;  // not for this controller: dropped
}

void Cia402Base::heartbeatIfDue(Nanoseconds now) {
  if (!heartbeat_on_ || now < next_heartbeat_) return;
  send(co::heartbeat(settings_.controller_node, co::NmtState::kOperational));
  next_heartbeat_ = now + settings_.controller_heartbeat;
}

std::int32_t Cia402Base::toUnits(double rad_per_s) const {
  const double limit = settings_.max_wheel_speed;
  const double clamped = rad_per_s > limit ? limit : (rad_per_s < -limit ? -limit : rad_per_s);
  return static_cast<std::int32_t>(std::lround(clamped * units_per_rad_));
}

WheelArray Cia402Base::wheelPositions() const {
  WheelArray angle{};
  for (std::size_t w = 0; w < angle.size(); ++w) angle[w] = drives_[w].position_units / units_per_rad_;
  return angle;
}

// ---------------------------------------------------------------------------------- bring-up

template <class Done>
bool Cia402Base::waitUntil(Nanoseconds timeout, Done&& done) {
  const Nanoseconds deadline = clock_.now() + timeout;
  while (true) {  // bounded by the deadline
    pump(clock_.now());
    if (done()) return true;
    if (clock_.now() >= deadline) return false;
    clock_.sleepUntil(clock_.now() + kMillisecond);
  }
}

bool Cia402Base::sdoExchange(int wheel, const co::Sdo& request, co::Sdo& reply, const char* what) {
  const std::uint8_t node = settings_.nodes[std::size_t(wheel)];
  sdo_wheel_ = wheel;
  sdo_answered_ = false;
  send(co::sdoRequest(node, request));
  const bool answered = waitUntil(settings_.sdo_timeout, [&] {
    return sdo_answered_ && sdo_reply_.index == request.index && sdo_reply_.sub == request.sub;
  });
  sdo_wheel_ = -1;
  if (!answered) {
    (void)fail("configure", "node %u: %s (0x%04X:%u): no SDO response within %.0f ms", node, what, request.index,
               request.sub, toMs(settings_.sdo_timeout));
    return false;
  }
  if (sdo_reply_.kind == co::SdoKind::kAbort) {
    (void)fail("configure", "node %u: %s (0x%04X:%u): SDO abort 0x%08X (%s)", node, what, request.index, request.sub,
               sdo_reply_.value, co::sdo::abortText(sdo_reply_.value));
    return false;
  }
  reply = sdo_reply_;
  return true;
}

bool Cia402Base::sdoWrite(int wheel, std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size,
                          const char* what) {
  co::Sdo reply;
  if (!sdoExchange(wheel, co::Sdo{co::SdoKind::kDownloadRequest, index, sub, value, size}, reply, what)) return false;
  if (reply.kind != co::SdoKind::kDownloadResponse) {
    (void)fail("configure", "node %u: %s (0x%04X:%u): not a download response", settings_.nodes[std::size_t(wheel)],
               what, index, sub);
    return false;
  }
  return true;
}

bool Cia402Base::sdoRead(int wheel, std::uint16_t index, std::uint8_t sub, std::uint32_t& value, const char* what) {
  co::Sdo reply;
  if (!sdoExchange(wheel, co::Sdo{co::SdoKind::kUploadRequest, index, sub, 0, 4}, reply, what)) return false;
  if (reply.kind != co::SdoKind::kUploadResponse) {
    (void)fail("configure", "node %u: %s (0x%04X:%u): not an upload response", settings_.nodes[std::size_t(wheel)],
               what, index, sub);
    return false;
  }
  value = reply.value;
  return true;
}

bool Cia402Base::bootAll() {
  booted_ = {};
  for (std::uint8_t node : settings_.nodes) send(co::nmt(co::NmtCommand::kResetCommunication, node));
  if (waitUntil(settings_.boot_timeout, [&] { return booted_[0] && booted_[1] && booted_[2] && booted_[3]; })) {
    return true;
  }
  for (int w = 0; w < kWheels; ++w) {
    if (!booted_[std::size_t(w)]) {
      (void)fail("boot-up", "node %u: no boot-up frame within %.0f ms of the NMT reset communication",
                 settings_.nodes[std::size_t(w)], toMs(settings_.boot_timeout));
      break;
    }
  }
  return false;
}

bool Cia402Base::configureDrive(int w) {
  const std::uint8_t n = settings_.nodes[std::size_t(w)];
  const bool csv = isCsv(settings_);
  const std::uint32_t rpdo = co::kRpdo1Base + n, tpdo1 = co::kTpdo1Base + n, tpdo2 = co::kTpdo2Base + n;
  const std::uint8_t type = csv ? 1 : 0xFF;
  const std::uint32_t ramp = static_cast<std::uint32_t>(std::lround(settings_.wheel_acceleration * units_per_rad_));
  const std::uint32_t quick = static_cast<std::uint32_t>(std::lround(settings_.quick_stop_deceleration * units_per_rad_));
  // clang-format off
  const bool ok =
      sdoWrite(w, od::kModesOfOperation, 0, static_cast<std::uint8_t>(settings_.mode), 1, "write the mode of operation") &&
      sdoWrite(w, od::kProducerHeartbeat, 0, msField(settings_.drive_heartbeat), 2, "write the producer heartbeat") &&
      sdoWrite(w, od::kConsumerHeartbeat, 1, std::uint32_t{settings_.controller_node} << 16 | msField(settings_.consumer_time), 4,
               "write the consumer heartbeat") &&
      sdoWrite(w, od::kAbortConnectionOption, 0, 3, 2, "write the abort connection option (quick stop)") &&
      sdoWrite(w, od::kQuickStopOption, 0, static_cast<std::uint16_t>(settings_.quick_stop_option), 2, "write the quick stop option") &&
      sdoWrite(w, od::kProfileAcceleration, 0, ramp, 4, "write the profile acceleration") &&
      sdoWrite(w, od::kProfileDeceleration, 0, ramp, 4, "write the profile deceleration") &&
      sdoWrite(w, od::kQuickStopDeceleration, 0, quick, 4, "write the quick stop deceleration") &&
      // RPDO1: controlword + target velocity (the mapping procedure of CiA 301)
      sdoWrite(w, od::kRpdo1Communication, 1, od::kPdoInvalid | rpdo, 4, "disable RPDO1") &&
      sdoWrite(w, od::kRpdo1Mapping, 0, 0, 1, "clear the RPDO1 mapping") &&
      sdoWrite(w, od::kRpdo1Mapping, 1, od::mapping(od::kControlword, 0, 16), 4, "map the controlword") &&
      sdoWrite(w, od::kRpdo1Mapping, 2, od::mapping(od::kTargetVelocity, 0, 32), 4, "map the target velocity") &&
      sdoWrite(w, od::kRpdo1Mapping, 0, 2, 1, "set the RPDO1 mapping count") &&
      sdoWrite(w, od::kRpdo1Communication, 2, type, 1, "write the RPDO1 transmission type") &&
      sdoWrite(w, od::kRpdo1Communication, 1, rpdo, 4, "enable RPDO1") &&
      // TPDO1: statusword + velocity actual
      sdoWrite(w, od::kTpdo1Communication, 1, od::kPdoInvalid | tpdo1, 4, "disable TPDO1") &&
      sdoWrite(w, od::kTpdo1Mapping, 0, 0, 1, "clear the TPDO1 mapping") &&
      sdoWrite(w, od::kTpdo1Mapping, 1, od::mapping(od::kStatusword, 0, 16), 4, "map the statusword") &&
      sdoWrite(w, od::kTpdo1Mapping, 2, od::mapping(od::kVelocityActual, 0, 32), 4, "map the velocity actual") &&
      sdoWrite(w, od::kTpdo1Mapping, 0, 2, 1, "set the TPDO1 mapping count") &&
      sdoWrite(w, od::kTpdo1Communication, 2, type, 1, "write the TPDO1 transmission type") &&
      sdoWrite(w, od::kTpdo1Communication, 5, csv ? 0 : msField(settings_.cycle), 2, "write the TPDO1 event timer") &&
      sdoWrite(w, od::kTpdo1Communication, 1, tpdo1, 4, "enable TPDO1") &&
      // TPDO2: position actual (odometry)
      sdoWrite(w, od::kTpdo2Communication, 1, od::kPdoInvalid | tpdo2, 4, "disable TPDO2") &&
      sdoWrite(w, od::kTpdo2Mapping, 0, 0, 1, "clear the TPDO2 mapping") &&
      sdoWrite(w, od::kTpdo2Mapping, 1, od::mapping(od::kPositionActual, 0, 32), 4, "map the position actual") &&
      sdoWrite(w, od::kTpdo2Mapping, 0, 1, 1, "set the TPDO2 mapping count") &&
      sdoWrite(w, od::kTpdo2Communication, 2, type, 1, "write the TPDO2 transmission type") &&
      sdoWrite(w, od::kTpdo2Communication, 5, csv ? 0 : msField(settings_.cycle), 2, "write the TPDO2 event timer") &&
      sdoWrite(w, od::kTpdo2Communication, 1, tpdo2, 4, "enable TPDO2") &&
      (!csv || (sdoWrite(w, od::kInterpolationPeriod, 1, msField(settings_.cycle), 1, "write the interpolation period") &&
                sdoWrite(w, od::kInterpolationPeriod, 2, 0xFD, 1, "write the interpolation period's exponent (−3)")));
  // clang-format on
  if (!ok) return false;
  // The mode takes effect when the drive says so in 0x6061.
  const Nanoseconds deadline = clock_.now() + settings_.state_timeout;
  std::uint32_t shown = 0;
  while (true) {  // bounded by the deadline
    if (!sdoRead(w, od::kModesOfOperationDisplay, 0, shown, "read back the mode of operation")) return false;
    if (static_cast<std::int8_t>(shown & 0xFF) == settings_.mode) return true;
    if (clock_.now() >= deadline) {
      (void)fail("configure", "node %u: the mode of operation shows %d, not %d, after %.0f ms", n,
                 static_cast<std::int8_t>(shown & 0xFF), settings_.mode, toMs(settings_.state_timeout));
      return false;
    }
    clock_.sleepUntil(clock_.now() + 2 * kMillisecond);
  }
}

bool Cia402Base::configureAll() {
  drives_ = {};
  if (!bootAll()) return false;
  for (int w = 0; w < kWheels; ++w) {
    if (!configureDrive(w)) return false;
  }
  needs_configuration_ = false;
  return true;
}

bool Cia402Base::startAll() {
  for (std::uint8_t node : settings_.nodes) send(co::nmt(co::NmtCommand::kStart, node));
  heartbeat_on_ = true;  // the drives supervise this side from its first heartbeat on
  next_heartbeat_ = clock_.now();
  const bool started = waitUntil(settings_.heartbeat_timeout, [&] {
    for (const DriveDiagnostics& d : drives_) {
      if (d.nmt != co::NmtState::kOperational) return false;
    }
    return true;
  });
  if (started) return true;
  for (int w = 0; w < kWheels; ++w) {
    if (drives_[std::size_t(w)].nmt != co::NmtState::kOperational) {
      (void)fail("NMT start", "node %u: its heartbeat does not report operational within %.0f ms (state 0x%02X)",
                 settings_.nodes[std::size_t(w)], toMs(settings_.heartbeat_timeout),
                 static_cast<unsigned>(drives_[std::size_t(w)].nmt));
      break;
    }
  }
  return false;
}

bool Cia402Base::enableAll(const char* step) {
  // Each cycle every drive gets the controlword that moves it one transition on; a fault is
  // reset on a rising edge of bit 7 (0x0000, then 0x0080).
  std::array<co::PowerState, kWheels> seen{};
  std::array<Nanoseconds, kWheels> since{};
  seen.fill(co::PowerState::kUnknown);
  since.fill(clock_.now());
  while (true) {  // bounded: every drive either advances within state_timeout or the loop fails
    const Nanoseconds now = clock_.now();
    pump(now);
    bool all_enabled = true;
    for (int w = 0; w < kWheels; ++w) {
      const std::size_t i = std::size_t(w);
      const co::PowerState state = co::decodeStatusword(drives_[i].statusword);
      if (drives_[i].last_tpdo == 0) {
        all_enabled = false;  // no statusword yet
      } else if (state != co::PowerState::kOperationEnabled) {
        all_enabled = false;
      }
      if (state != seen[i]) {
        seen[i] = state;
        since[i] = now;
      } else if (state != co::PowerState::kOperationEnabled && now - since[i] > settings_.state_timeout) {
        (void)fail(step, "node %u: stuck in %s for %.0f ms (statusword 0x%04X)", settings_.nodes[i], co::toString(state),
                   toMs(settings_.state_timeout), drives_[i].statusword);
        return false;
      }
      std::uint16_t& cw = controlword_[i];
      switch (state) {
        case co::PowerState::kFault:
        case co::PowerState::kFaultReactionActive:
          cw = (cw & co::controlword::kFaultReset) ? co::controlword::kDisableVoltage : co::controlword::kFaultReset;
          break;
        case co::PowerState::kSwitchOnDisabled: cw = co::controlword::kShutdown; break;
        case co::PowerState::kReadyToSwitchOn: cw = co::controlword::kSwitchOn; break;
        case co::PowerState::kSwitchedOn:
        case co::PowerState::kOperationEnabled: cw = co::controlword::kEnableOperation; break;
        case co::PowerState::kQuickStopActive: cw = co::controlword::kDisableVoltage; break;
        case co::PowerState::kNotReadyToSwitchOn:
        case co::PowerState::kUnknown: cw = co::controlword::kDisableVoltage; break;
      }
    }
    if (all_enabled) return true;
    if (isCsv(settings_)) send(co::sync());
    for (int w = 0; w < kWheels; ++w) send(co::rpdo1(settings_.nodes[std::size_t(w)], controlword_[std::size_t(w)], 0));
    clock_.sleepUntil(now + settings_.cycle);
  }
}

Status Cia402Base::configure() {
  if (lifecycle_.state() != DeviceState::kUnconfigured) return fail("configure", "not unconfigured");
  clearError();
  heartbeat_on_ = false;
  if (!configureAll()) return Status::kError;
  return lifecycle_.configure();
}

Status Cia402Base::activate() {
  if (lifecycle_.state() != DeviceState::kInactive) return fail("activate", "not configured");
  clearError();
  if (needs_configuration_ && !configureAll()) return Status::kError;
  if (!startAll()) return Status::kError;
  controlword_.fill(co::controlword::kDisableVoltage);
  if (!enableAll("enable")) return Status::kError;
  fault_ = BaseFault::kNone;
  fault_wheel_ = -1;
  last_cycle_ = clock_.now();
  return lifecycle_.activate();
}

Status Cia402Base::deactivate() {
  if (!lifecycle_.active()) return fail("deactivate", "not active");
  for (std::uint8_t node : settings_.nodes) send(co::rpdo1(node, co::controlword::kShutdown, 0));
  // Reset communication: the drives forget this side's heartbeat and wait, disabled, to be
  // configured again.
  for (std::uint8_t node : settings_.nodes) send(co::nmt(co::NmtCommand::kResetCommunication, node));
  heartbeat_on_ = false;
  needs_configuration_ = true;
  return lifecycle_.deactivate();
}

void Cia402Base::sendQuickStops() {
  for (std::uint8_t node : settings_.nodes) send(co::rpdo1(node, co::controlword::kQuickStop, 0));
}

void Cia402Base::latch(BaseFault fault, int wheel) {
  fault_ = fault;
  fault_wheel_ = wheel;
  sendQuickStops();  // the safe state first, the report after
}

void Cia402Base::onError() {
  sendQuickStops();
  if (fault_ == BaseFault::kNone) fault_wheel_ = -1;
  lifecycle_.fault();
}

Status Cia402Base::recover() {
  if (lifecycle_.state() != DeviceState::kFault && !(lifecycle_.active() && fault_ != BaseFault::kNone)) {
    return fail("recover", "there is no fault to recover from");
  }
  clearError();
  if (lifecycle_.active()) lifecycle_.fault();
  const Nanoseconds now = clock_.now();
  pump(now);
  for (int w = 0; w < kWheels; ++w) {
    if (drives_[std::size_t(w)].nmt != co::NmtState::kOperational || now - drives_[std::size_t(w)].last_heartbeat > settings_.heartbeat_timeout) {
      needs_configuration_ = true;  // a drive that rebooted or went silent starts from scratch
    }
  }
  if (needs_configuration_ && !(configureAll() && startAll())) return Status::kError;
  controlword_.fill(co::controlword::kDisableVoltage);
  for (DriveDiagnostics& d : drives_) d.emcy_code = d.emcy_register = 0;
  if (!enableAll("recover")) return Status::kError;
  fault_ = BaseFault::kNone;
  fault_wheel_ = -1;
  last_cycle_ = clock_.now();
  (void)lifecycle_.recover();
  return lifecycle_.activate();
}

// ---------------------------------------------------------------------------------- the cycle

void Cia402Base::supervise(Nanoseconds now) {
  if (fault_ != BaseFault::kNone) return;
  const can::BusStatus& bus = bus_.status();
  if (bus.bus_off) return latch(BaseFault::kBusOff, -1);
  if (bus.error_passive) return latch(BaseFault::kErrorPassive, -1);
  for (int w = 0; w < kWheels; ++w) {
    const DriveDiagnostics& d = drives_[std::size_t(w)];
    if (now - d.last_heartbeat > settings_.heartbeat_timeout) return latch(BaseFault::kHeartbeatLost, w);
    if (d.nmt != co::NmtState::kOperational) return latch(BaseFault::kNotOperational, w);
    const co::PowerState state = co::decodeStatusword(d.statusword);
    if (state == co::PowerState::kFault || state == co::PowerState::kFaultReactionActive) {
      return latch(BaseFault::kDriveFault, w);
    }
    if (state != co::PowerState::kOperationEnabled) return latch(BaseFault::kNotEnabled, w);
    if (now - d.last_tpdo > settings_.stale_timeout) return latch(BaseFault::kStaleFeedback, w);
  }
}

Status Cia402Base::read(BaseState& state) {
  if (!lifecycle_.active()) {
    state.faults |= kFaultNotActive;
    return Status::kError;
  }
  const Nanoseconds now = clock_.now();
  pump(now);
  supervise(now);
  Nanoseconds newest = 0;
  for (int w = 0; w < kWheels; ++w) {
    const DriveDiagnostics& d = drives_[std::size_t(w)];
    state.wheel_velocity[std::size_t(w)] = d.velocity_units / units_per_rad_;
    newest = d.last_tpdo > newest ? d.last_tpdo : newest;
  }
  state.stamp = newest;
  state.faults = kFaultNone;
  state.drive_error = fault_wheel_ >= 0 ? drives_[std::size_t(fault_wheel_)].emcy_code : 0;
  switch (fault_) {
    case BaseFault::kNone: break;
    case BaseFault::kHeartbeatLost:
    case BaseFault::kBusOff:
    case BaseFault::kErrorPassive: state.faults |= kFaultLinkLost; break;
    case BaseFault::kStaleFeedback: state.faults |= kFaultStale; break;
    case BaseFault::kNotOperational:
    case BaseFault::kEmergency:
    case BaseFault::kDriveFault:
    case BaseFault::kNotEnabled: state.faults |= kFaultDriveError; break;
    case BaseFault::kBadCommand: state.faults |= kFaultLimitViolation; break;
  }
  return Status::kOk;
}

Status Cia402Base::write(const BaseCommand& command) {
  if (!lifecycle_.active()) return Status::kError;
  const Nanoseconds now = clock_.now();
  // The bus load was computed for one exchange per cycle: a faster caller is held to it.
  if (now - last_cycle_ < settings_.cycle - settings_.cycle / 4) {
    ++counters_.cycles_skipped;
    return Status::kOk;
  }
  last_cycle_ = now;
  heartbeatIfDue(now);
  if (fault_ != BaseFault::kNone) {  // only quick stops go out after a fault, never a stale command
    sendQuickStops();
    return Status::kError;
  }
  std::array<std::int32_t, kWheels> target{};
  for (int w = 0; w < kWheels; ++w) {
    const double speed = command.wheel_velocity[std::size_t(w)];
    if (!std::isfinite(speed)) {
      ++counters_.refused_commands;
      latch(BaseFault::kBadCommand, w);
      return Status::kError;
    }
    target[std::size_t(w)] = toUnits(speed);
  }
  if (isCsv(settings_)) send(co::sync());
  for (int w = 0; w < kWheels; ++w) {
    send(co::rpdo1(settings_.nodes[std::size_t(w)], co::controlword::kEnableOperation, target[std::size_t(w)]));
  }
  return Status::kOk;
}

}  // namespace teleloco::hal
