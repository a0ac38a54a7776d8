#pragma once
/// @file cia402_drives.h
/// The four wheel drives of the base as a CANopen master sees them (docs/protocols.md §2): a
/// strict CiA 301 slave (NMT, boot-up, heartbeat producer and consumer, expedited SDO server,
/// PDOs with configurable mapping, SYNC, EMCY) with the CiA 402 power state machine and the
/// profile velocity (3) and cyclic synchronous velocity (9) modes, in front of a wheel plant.
/// It refuses what a real drive refuses, with the CiA 301 abort code, so that a master's bugs
/// show. Fault injection per node: a dead node, a drive fault, lost or late TPDOs, SDO aborts, an
/// SDO server that stops answering. Driven by step(now) on the bus's time line; single-threaded,
/// nothing allocated after construction.
///
/// Where the standards leave a choice, it behaves as follows (a master must cope with each):
/// - 0x6060 is 0 (no mode) after a reset node: no motion until the master selects 3 or 9;
/// - a TPDO of type 0xFE/0xFF with event timer 0 is never sent (no change-of-state events);
///   TPDO types 0 and 241–253 are refused (0x06090030); RPDO types 0–240 act at the next SYNC;
/// - an RPDO type 1–240 delays the controlword too: in csv the power state machine needs SYNCs;
/// - a PDO whose DLC is not its mapped length is ignored (no EMCY 0x8210);
/// - a heartbeat is sent at once on every NMT state change (when 0x1017 ≠ 0), then every period;
/// - no SDO and no EMCY in stopped; the consumer heartbeat is supervised in every booted state;
/// - a consumer-heartbeat error clears (EMCY 0x0000) at the producer's next heartbeat;
/// - 0x6007 also acts on NMT stop and reset communication while operation enabled (CiA 402);
/// - 0x605A 1 and 5 ramp with 0x6084, 2 and 6 with 0x6085, 3, 4, 7, 8 stop at once; the fault
///   reaction ramps with 0x6085;
/// - 0x6064 wraps modulo 2^32 like an encoder counter.

#include <array>
#include <cstdint>

#include "hal/linux/can_transport.h"
#include "hal/linux/canopen.h"
#include "hal/time.h"

namespace teleloco::sim {

class World;

/// The wheels behind the drives (wheel order FL, FR, RL, RR).
class WheelPlant {
 public:
  virtual ~WheelPlant() = default;
  virtual void command(const std::array<double, 4>& speed) = 0;  ///< [rad/s] wheel side
  virtual std::array<double, 4> speeds() const = 0;              ///< measured [rad/s]
};

/// A plant whose wheels follow their command at once (for tests).
class IdealWheels final : public WheelPlant {
 public:
  void command(const std::array<double, 4>& speed) override { speed_ = speed; }
  std::array<double, 4> speeds() const override { return speed_; }

 private:
  std::array<double, 4> speed_{};
};

/// The world's wheel model (lag and limits, sim_hal/world/world.h); the caller steps the world.
class WorldWheels final : public WheelPlant {
 public:
  explicit WorldWheels(World& world) : world_(world) {}
  void command(const std::array<double, 4>& speed) override;
  std::array<double, 4> speeds() const override;

 private:
  World& world_;
};

/// Emulator settings; they must match the controller's units. (Not `DriveSettings`: that name
/// is the world's drive model in world.h, in this namespace.)
struct Cia402Settings {
  std::array<std::uint8_t, 4> nodes{1, 2, 3, 4};  ///< node ids (1–127), wheel order
  double gear_ratio = 20.0;                       ///< motor revolutions per wheel revolution
  double encoder_counts_per_rev = 4096.0;  ///< per motor revolution; velocity unit = counts/s
  hal::Nanoseconds boot_delay = 10 * hal::kMillisecond;        ///< reset → boot-up frame
  hal::Nanoseconds mode_switch_delay = 5 * hal::kMillisecond;  ///< 0x6060 write → 0x6061 shows it
  double velocity_window = 0.01;  ///< |actual − target| for statusword bit 10 [rad/s, wheel side]
};

class Cia402Drives {
 public:
  static constexpr int kWheels = 4;
  static constexpr int kDelayQueue = 64;    ///< late TPDOs held per node (more are dropped)
  static constexpr int kSdoAbortRules = 8;  ///< abortSdo() indices per node

  /// Defaults after a reset (application objects), in drive units.
  static constexpr std::int16_t kDefaultAbortConnectionOption = 1;  ///< 0x6007: fault
  static constexpr std::int16_t kDefaultQuickStopOption = 2;        ///< 0x605A
  static constexpr std::uint32_t kDefaultAcceleration = 100000;     ///< 0x6083, 0x6084 [units/s²]
  static constexpr std::uint32_t kDefaultQuickStopDeceleration = 500000;  ///< 0x6085 [units/s²]

  Cia402Drives(can::Transport& bus, WheelPlant& wheels, Cia402Settings settings = {});

  /// Reads every pending frame and reacts, runs the timers (boot-up, producer heartbeat, consumer
  /// heartbeat supervision, TPDO event timers, the velocity ramps), commands the wheels. Call it
  /// every millisecond (or finer) with the bus's time line; the first call is the power-on.
  /// Bounded (at most kMaxFramesPerStep frames read), allocation-free.
  void step(hal::Nanoseconds now);
  static constexpr int kMaxFramesPerStep = 1024;

  // --- fault injection (wheel = 0..3) ---
  /// Cut from the bus: sends nothing and reads nothing (its own supervision then sees the master
  /// go silent); the drive's application keeps running.
  void silence(int wheel, bool silent);
  /// EMCY (code, error register bit 0 + the code's class bit) and the fault reaction (quick-stop
  /// ramp, then fault). Classes: 0x2xxx current, 0x3xxx voltage, 0x4xxx temperature, 0x81xx /
  /// 0x82xx communication, 0xFFxx manufacturer.
  void raiseFault(int wheel, std::uint16_t error_code);
  void dropTpdos(int wheel, int count);  ///< the next `count` TPDOs of that node are not sent
  void delayTpdos(int wheel,
                  hal::Nanoseconds delay);  ///< its TPDOs go out `delay` late (0 = normal)
  /// Every SDO access to `index` aborts with `code` (code 0 removes the rule).
  void abortSdo(int wheel, std::uint16_t index, std::uint32_t code);
  /// After `count` more SDO requests it answers (and executes) none; count < 0 answers again.
  void stopAnsweringSdoAfter(int wheel, int count);

  // --- observation ---
  canopen::PowerState powerState(int wheel) const;
  canopen::NmtState nmtState(int wheel) const;  ///< kBootUp while initialising
  std::int8_t modeDisplay(int wheel) const;
  double commandedSpeed(int wheel) const;  ///< what it tells the wheel [rad/s]
  std::uint8_t errorRegister(int wheel) const;
  struct Counters {
    std::uint64_t heartbeat_timeouts = 0;
    std::uint64_t quick_stops = 0;  ///< entries into quick stop active
    std::uint64_t emcy_sent = 0;
    std::uint64_t sdo_aborts = 0;  ///< aborts sent
    std::uint64_t rpdos = 0;       ///< RPDOs accepted
    std::uint64_t tpdos = 0;       ///< TPDOs sent
    std::uint64_t ignored = 0;     ///< frames for this node ignored (wrong DLC, wrong state)
  };
  const Counters& counters(int wheel) const;

 private:
  struct Pdo {
    std::uint32_t cob_id = 0;            ///< sub 1 (bit 31 = invalid)
    std::uint8_t type = 0xFF;            ///< sub 2
    std::uint16_t event_timer = 0;       ///< sub 5 [ms]
    std::uint8_t count = 0;              ///< mapping sub 0
    std::array<std::uint32_t, 8> map{};  ///< mapping subs 1–8
    bool valid() const { return (cob_id & canopen::od::kPdoInvalid) == 0; }
    // runtime
    hal::Nanoseconds next_event = 0;
    int sync_count = 0;
    bool pending = false;  ///< synchronous RPDO waiting for the SYNC
    std::array<std::uint32_t, 8> pending_values{};
  };
  enum class Supervision : std::uint8_t { kOff, kWaiting, kActive, kTimedOut };
  struct Delayed {
    hal::Nanoseconds due = 0;
    can::Frame frame{};
  };
  struct Node {
    std::uint8_t id = 0;
    // NMT
    canopen::NmtState nmt = canopen::NmtState::kBootUp;
    bool booting = false;
    hal::Nanoseconds boot_at = 0;
    // communication objects
    std::uint16_t heartbeat_ms = 0;  ///< 0x1017
    std::uint32_t consumer = 0;      ///< 0x1016 sub 1
    Pdo rpdo1, tpdo1, tpdo2;
    hal::Nanoseconds next_heartbeat = 0;
    Supervision supervision = Supervision::kOff;
    hal::Nanoseconds last_heartbeat = 0;
    // application objects
    std::int16_t abort_connection = kDefaultAbortConnectionOption;  ///< 0x6007
    std::int16_t quick_stop_option = kDefaultQuickStopOption;       ///< 0x605A
    std::int8_t mode = 0;                                           ///< 0x6060
    std::int8_t mode_display = 0;                                   ///< 0x6061
    hal::Nanoseconds mode_at = 0;
    bool mode_pending = false;
    std::uint16_t controlword = 0;                                          ///< 0x6040
    std::int32_t target = 0;                                                ///< 0x60FF
    std::uint32_t acceleration = kDefaultAcceleration;                      ///< 0x6083
    std::uint32_t deceleration = kDefaultAcceleration;                      ///< 0x6084
    std::uint32_t quick_stop_deceleration = kDefaultQuickStopDeceleration;  ///< 0x6085
    std::uint8_t interpolation_period = 0;                                  ///< 0x60C2 sub 1
    std::int8_t interpolation_index = -3;                                   ///< 0x60C2 sub 2
    std::uint16_t error_code = 0;                                           ///< 0x603F
    std::uint8_t fault_register = 0;  ///< 0x1001 bits of the drive fault
    bool comm_error = false;          ///< 0x1001 bits 0 and 4 from the heartbeat consumer
    canopen::PowerState power = canopen::PowerState::kNotReadyToSwitchOn;
    double command_units = 0.0;        ///< the ramp's output [units]
    double position_units = 0.0;       ///< integrated measured speed [units]
    std::int32_t velocity_actual = 0;  ///< 0x606C
    // fault injection
    bool silent = false;
    int drop_tpdos = 0;
    hal::Nanoseconds tpdo_delay = 0;
    std::array<Delayed, kDelayQueue> delayed{};
    int delayed_head = 0;
    int delayed_count = 0;
    std::array<std::uint16_t, kSdoAbortRules> abort_index{};
    std::array<std::uint32_t, kSdoAbortRules> abort_code{};
    int sdo_answers_left = -1;
    Counters counters{};
  };

  static Pdo& pdoFor(Node& n, std::uint16_t index);
  static const Pdo& pdoFor(const Node& n, std::uint16_t index);
  void powerOn(hal::Nanoseconds now);
  void reset(Node& n, bool application, hal::Nanoseconds now);
  void resetCommunication(Node& n);
  void resetApplication(Node& n);
  void setNmt(Node& n, canopen::NmtState state, hal::Nanoseconds now);
  void handle(Node& n, const can::Frame& f, hal::Nanoseconds now);
  void handleNmt(Node& n, const can::Frame& f, hal::Nanoseconds now);
  void handleSdo(Node& n, const can::Frame& f, hal::Nanoseconds now);
  void handleSync(Node& n, hal::Nanoseconds now);
  void handleRpdo(Node& n, const can::Frame& f);
  void applyRpdo(Node& n, const std::array<std::uint32_t, 8>& values);
  std::uint32_t read(const Node& n, std::uint16_t index, std::uint8_t sub, std::uint32_t& value,
                     std::uint8_t& size) const;
  std::uint32_t write(Node& n, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                      std::uint8_t size, hal::Nanoseconds now);
  static std::uint32_t writePdo(Pdo& p, bool rpdo, bool mapping, std::uint8_t sub,
                                std::uint32_t value, hal::Nanoseconds now);
  void writeControlword(Node& n, std::uint16_t controlword);
  void abortConnection(Node& n, std::uint16_t code);
  void quickStop(Node& n);
  void faultReset(Node& n);
  void enterFault(Node& n, std::uint16_t code, std::uint8_t error_register);
  void heartbeatReceived(Node& n, const can::Frame& f, hal::Nanoseconds now);
  bool targetReached(const Node& n) const;
  void setPower(Node& n, canopen::PowerState state);
  void runClock(Node& n, hal::Nanoseconds now);   ///< boot-up, mode display (before the frames)
  void runTimers(Node& n, hal::Nanoseconds now);  ///< heartbeat producer and consumer (after them)
  void runDrive(Node& n, double dt);
  void sendTpdo(Node& n, const Pdo& p, hal::Nanoseconds now);
  void flushDelayed(Node& n, hal::Nanoseconds now);
  bool send(Node& n, const can::Frame& f);
  void sendEmcy(Node& n, std::uint16_t code);
  std::uint16_t statusword(const Node& n) const;
  std::uint8_t errorRegisterOf(const Node& n) const;
  std::uint32_t objectValue(const Node& n, std::uint32_t entry) const;

  can::Transport& bus_;
  WheelPlant& wheels_;
  Cia402Settings settings_;
  double units_per_rad_s_;
  std::array<Node, kWheels> nodes_{};
  bool powered_ = false;
  hal::Nanoseconds last_ = 0;
};

}  // namespace teleloco::sim
