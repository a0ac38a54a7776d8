#pragma once
/// @file cia402_base.h
/// The hal::Base backend for four CiA 402 wheel drives on one CAN bus (docs/protocols.md §2):
/// the CANopen master's bring-up (NMT reset → boot-up → SDO configuration with read-back → NMT
/// start → the power state machine), the cyclic exchange (RPDO1 out, TPDO1/TPDO2 in, the
/// controller's heartbeat, SYNC in csv mode) and the supervision that takes the base to its safe
/// state (quick stop to every drive) on any drive, bus or timing fault. It sits on a
/// can::Transport, so the same code runs on SocketCAN and on the in-memory bus of the host
/// tests. configure/activate/recover block (bounded by their timeouts, sleeping on the injected
/// clock); read/write never block, never allocate, never throw.

#include <array>
#include <cstdint>
#include <string>

#include "hal/base.h"
#include "hal/clock.h"
#include "hal/linux/can_transport.h"
#include "hal/linux/canopen.h"

namespace teleloco::hal {

struct Cia402BaseSettings {
  std::string name = "base";
  std::array<std::uint8_t, kWheels> nodes{1, 2, 3, 4};  ///< FL, FR, RL, RR
  std::uint8_t controller_node = 127;
  std::int8_t mode = canopen::kModeProfileVelocity;     ///< 3 pv or 9 csv (with SYNC)
  Nanoseconds cycle = 5 * kMillisecond;                 ///< the base frame's period [ns]
  double bit_rate = 1e6;                                ///< [bit/s]
  double max_bus_load = 0.6;                            ///< refused above [1]
  double gear_ratio = 20.0;                             ///< motor revolutions per wheel revolution
  double encoder_counts_per_rev = 4096.0;               ///< per motor revolution
  double wheel_acceleration = 40.0;                     ///< the drives' profile ramp [rad/s²]
  double quick_stop_deceleration = 80.0;                ///< [rad/s²]
  std::int16_t quick_stop_option = 2;                   ///< 0x605A
  double max_wheel_speed = 20.0;                        ///< commands are clamped to it [rad/s]
  Nanoseconds drive_heartbeat = 50 * kMillisecond;      ///< 0x1017 of each drive
  Nanoseconds controller_heartbeat = 20 * kMillisecond; ///< this side's heartbeat period
  Nanoseconds consumer_time = 100 * kMillisecond;       ///< 0x1016: a drive stops after this silence
  Nanoseconds heartbeat_timeout = 150 * kMillisecond;   ///< a drive's heartbeat missing → fault
  Nanoseconds stale_timeout = 50 * kMillisecond;        ///< no TPDO1 from a drive → fault
  Nanoseconds boot_timeout = 2 * kSecond;
  Nanoseconds sdo_timeout = 100 * kMillisecond;
  Nanoseconds state_timeout = 400 * kMillisecond;       ///< per power-state transition
};

/// Throws std::invalid_argument naming the field, its value, unit and range.
void validate(const Cia402BaseSettings& settings);

/// The worst-case bus load of a configuration (docs/protocols.md §2.4) [1].
double busLoad(const Cia402BaseSettings& settings);

/// Why the base went to its safe state.
enum class BaseFault : std::uint8_t {
  kNone,
  kHeartbeatLost,     ///< a drive's heartbeat missing past heartbeat_timeout
  kNotOperational,    ///< a drive's NMT state left operational
  kEmergency,         ///< a drive sent an EMCY
  kDriveFault,        ///< a statusword in fault or fault reaction
  kNotEnabled,        ///< a statusword left operation enabled (quick stop, disabled)
  kStaleFeedback,     ///< no TPDO1 from a drive within stale_timeout
  kBusOff,
  kErrorPassive,
  kBadCommand,        ///< a non-finite wheel speed was commanded
};
const char* toString(BaseFault fault);

struct DriveDiagnostics {
  canopen::NmtState nmt = canopen::NmtState::kBootUp;
  std::uint16_t statusword = 0;
  std::int32_t velocity_units = 0;
  std::int32_t position_units = 0;
  std::uint16_t emcy_code = 0;        ///< the last EMCY's error code
  std::uint8_t emcy_register = 0;     ///< and its error register
  Nanoseconds last_heartbeat = 0;
  Nanoseconds last_tpdo = 0;
};

struct Cia402Counters {
  std::uint64_t frames_received = 0;
  std::uint64_t tpdos = 0;
  std::uint64_t heartbeats = 0;
  std::uint64_t emcys = 0;
  std::uint64_t malformed = 0;        ///< a known COB-ID with the wrong length (or an unparsable SDO)
  std::uint64_t unexpected = 0;       ///< a COB-ID not listened to, or an SDO response outside a transfer
  std::uint64_t frames_sent = 0;
  std::uint64_t queue_full = 0;       ///< ENOBUFS: dropped, never waited on
  std::uint64_t send_errors = 0;
  std::uint64_t cycles_skipped = 0;   ///< write() called before a cycle had passed
  std::uint64_t refused_commands = 0; ///< non-finite wheel speeds
};

class Cia402Base final : public LifecycleDevice<Base> {
 public:
  /// Validates the settings and refuses a bus load above max_bus_load (std::invalid_argument).
  Cia402Base(Cia402BaseSettings settings, can::Transport& bus, Clock& clock);

  const char* name() const override { return settings_.name.c_str(); }
  Status configure() override;   ///< NMT reset, boot-up, SDO configuration
  Status activate() override;    ///< NMT start, power state machine to operation enabled
  Status deactivate() override;  ///< stop the wheels, disable, reset communication
  void onError() override;       ///< quick stop to every drive, then kFault

  Status read(BaseState& state) override;
  Status write(const BaseCommand& command) override;

  /// After a fault: fault reset (rising edge) and the power state machine again — a deliberate
  /// call, never automatic. kActive on success.
  Status recover() override;

  BaseFault fault() const { return fault_; }
  int faultWheel() const { return fault_wheel_; }  ///< −1: the bus
  const DriveDiagnostics& drive(int wheel) const { return drives_[std::size_t(wheel)]; }
  const Cia402Counters& counters() const { return counters_; }
  /// Wheel angles from position actual [rad] (odometry).
  WheelArray wheelPositions() const;
  double unitsPerRadPerSecond() const { return units_per_rad_; }

 private:
  void send(const can::Frame& frame);
  void pump(Nanoseconds now);
  void handle(const can::Frame& frame, Nanoseconds now);
  void heartbeatIfDue(Nanoseconds now);
  void supervise(Nanoseconds now);
  void latch(BaseFault fault, int wheel);
  void sendQuickStops();
  std::int32_t toUnits(double rad_per_s) const;

  // bring-up steps: false with error() set
  bool configureAll();  ///< boot-up and the SDO configuration of every drive
  bool bootAll();
  bool configureDrive(int wheel);
  bool sdoWrite(int wheel, std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size,
                const char* what);
  bool sdoRead(int wheel, std::uint16_t index, std::uint8_t sub, std::uint32_t& value, const char* what);
  bool sdoExchange(int wheel, const canopen::Sdo& request, canopen::Sdo& reply, const char* what);
  bool startAll();
  bool enableAll(const char* step);
  /// Waits (sleeping on the clock, pumping the bus) until done() or timeout; false on timeout.
  template <class Done>
  bool waitUntil(Nanoseconds timeout, Done&& done);

  Cia402BaseSettings settings_;
  can::Transport& bus_;
  Clock& clock_;
  double units_per_rad_ = 1.0;

  std::array<DriveDiagnostics, kWheels> drives_{};
  std::array<bool, kWheels> booted_{};
  std::array<std::uint16_t, kWheels> controlword_{};
  // The one SDO transfer in flight (bring-up only).
  int sdo_wheel_ = -1;
  bool sdo_answered_ = false;
  canopen::Sdo sdo_reply_{};

  bool heartbeat_on_ = false;
  Nanoseconds next_heartbeat_ = 0;
  Nanoseconds last_cycle_ = 0;
  bool needs_configuration_ = true;
  BaseFault fault_ = BaseFault::kNone;
  int fault_wheel_ = -1;
  Cia402Counters counters_{};
};

}  // namespace teleloco::hal
