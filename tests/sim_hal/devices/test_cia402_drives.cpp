// The CiA 402 drive emulator against a hand-written master on an in-memory bus: endpoint 0 is
// the emulator, endpoint 1 the master, which uses only the canopen.h builders and parsers. Time
// is a simulated line stepped 1 ms at a time.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <initializer_list>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "hal/linux/canopen.h"
#include "sim_hal/devices/cia402_drives.h"
#include "sim_hal/devices/memory_can_bus.h"
#include "tests/support/alloc_guard.h"

namespace teleloco::sim {
namespace {

using canopen::NmtCommand;
using canopen::NmtState;
using canopen::PowerState;
using canopen::Sdo;
using canopen::SdoKind;
namespace od = canopen::od;
namespace cw = canopen::controlword;

constexpr std::uint8_t kMaster = 127;
constexpr std::uint32_t kAccel = 100000;                         // 0x6083 [units/s²]
constexpr std::uint32_t kDecel = 50000;                          // 0x6084
constexpr std::uint32_t kQuickDecel = 400000;                    // 0x6085
const double kUnits = 20.0 * 4096.0 / (2.0 * std::numbers::pi);  // units per rad/s

struct Rx {
  hal::Nanoseconds t;
  can::Frame f;
};

std::uint8_t nodeOfWheel(int wheel) { return static_cast<std::uint8_t>(wheel + 1); }

class Cia402DrivesTest : public ::testing::Test {
 protected:
  Cia402DrivesTest() : drives_(bus_.endpoint(0), wheels_) { log_.reserve(1 << 16); }

  can::Transport& master() { return bus_.endpoint(1); }

  void send(const can::Frame& f) { EXPECT_EQ(master().send(f), can::SendResult::kOk); }

  /// One emulator step at now_, then the master reads what came; now_ moves on by 1 ms.
  void step(int count = 1) {
    for (int i = 0; i < count; ++i) {
      drives_.step(now_);
      can::Frame f;
      while (master().receive(f)) {
        if (record_) log_.push_back({now_, f});
      }
      now_ += hal::kMillisecond;
    }
  }

  std::vector<Rx> framesWithId(std::uint32_t id, std::size_t from = 0) const {
    std::vector<Rx> out;
    for (std::size_t i = from; i < log_.size(); ++i) {
      if (log_[i].f.id == id) out.push_back(log_[i]);
    }
    return out;
  }

  /// One SDO exchange (request, one step, the response).
  Sdo exchange(std::uint8_t node, const Sdo& request, bool* answered = nullptr) {
    const std::size_t mark = log_.size();
    send(canopen::sdoRequest(node, request));
    step();
    const std::vector<Rx> answers = framesWithId(canopen::kSdoResponseBase + node, mark);
    if (answered != nullptr) *answered = !answers.empty();
    Sdo out;
    out.kind = SdoKind::kAbort;
    out.value = 0xDEADBEEF;
    if (answers.size() != 1) {
      if (answered == nullptr) ADD_FAILURE() << "no single SDO answer from node " << int(node);
      return out;
    }
    EXPECT_TRUE(canopen::parseSdo(answers[0].f, false, out));
    EXPECT_EQ(out.index, request.index);
    EXPECT_EQ(out.sub, request.sub);
    return out;
  }

  /// 0 for a download response, else the abort code.
  std::uint32_t write(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                      std::uint8_t size) {
    Sdo r;
    r.kind = SdoKind::kDownloadRequest;
    r.index = index;
    r.sub = sub;
    r.value = value;
    r.size = size;
    const Sdo a = exchange(node, r);
    if (a.kind == SdoKind::kDownloadResponse) return 0;
    EXPECT_EQ(a.kind, SdoKind::kAbort);
    return a.value;
  }

  /// 0 and the value for an upload response, else the abort code.
  std::uint32_t read(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t& value,
                     std::uint8_t* size = nullptr) {
    Sdo r;
    r.kind = SdoKind::kUploadRequest;
    r.index = index;
    r.sub = sub;
    const Sdo a = exchange(node, r);
    if (a.kind == SdoKind::kUploadResponse) {
      value = a.value;
      if (size != nullptr) *size = a.size;
      return 0;
    }
    EXPECT_EQ(a.kind, SdoKind::kAbort);
    return a.value;
  }

  std::uint32_t readValue(std::uint8_t node, std::uint16_t index, std::uint8_t sub = 0) {
    std::uint32_t v = 0xDEADBEEF;
    EXPECT_EQ(read(node, index, sub, v), 0u) << std::hex << index;
    return v;
  }

  void boot() {
    step(static_cast<int>(10 - now_ / hal::kMillisecond) + 1);
    for (int w = 0; w < 4; ++w) ASSERT_EQ(drives_.nmtState(w), NmtState::kPreOperational);
  }

  /// The bring-up writes of docs/protocols.md §2.2 for one drive.
  void configure(std::uint8_t n, std::int8_t mode, std::uint16_t cycle_ms = 5) {
    const bool csv = mode == canopen::kModeCyclicSynchronousVelocity;
    EXPECT_EQ(write(n, od::kModesOfOperation, 0, static_cast<std::uint8_t>(mode), 1), 0u);
    EXPECT_EQ(write(n, od::kProducerHeartbeat, 0, 50, 2), 0u);
    EXPECT_EQ(write(n, od::kConsumerHeartbeat, 1, std::uint32_t{kMaster} << 16 | 100, 4), 0u);
    EXPECT_EQ(write(n, od::kAbortConnectionOption, 0, 3, 2), 0u);
    EXPECT_EQ(write(n, od::kQuickStopOption, 0, 2, 2), 0u);
    EXPECT_EQ(write(n, od::kProfileAcceleration, 0, kAccel, 4), 0u);
    EXPECT_EQ(write(n, od::kProfileDeceleration, 0, kDecel, 4), 0u);
    EXPECT_EQ(write(n, od::kQuickStopDeceleration, 0, kQuickDecel, 4), 0u);
    const std::uint8_t type = csv ? 1 : 0xFF;
    const std::uint16_t timer = csv ? 0 : cycle_ms;
    mapPdo(n, od::kRpdo1Communication, od::kRpdo1Mapping, canopen::kRpdo1Base + n,
           {od::mapping(od::kControlword, 0, 16), od::mapping(od::kTargetVelocity, 0, 32)}, type,
           0);
    mapPdo(n, od::kTpdo1Communication, od::kTpdo1Mapping, canopen::kTpdo1Base + n,
           {od::mapping(od::kStatusword, 0, 16), od::mapping(od::kVelocityActual, 0, 32)}, type,
           timer);
    mapPdo(n, od::kTpdo2Communication, od::kTpdo2Mapping, canopen::kTpdo2Base + n,
           {od::mapping(od::kPositionActual, 0, 32)}, type, timer);
    if (csv) {
      EXPECT_EQ(write(n, od::kInterpolationPeriod, 1, cycle_ms, 1), 0u);
      EXPECT_EQ(write(n, od::kInterpolationPeriod, 2, static_cast<std::uint8_t>(-3), 1), 0u);
    }
  }

  /// The remapping procedure: invalidate, sub 0 = 0, the entries, sub 0 = n, type, timer, valid.
  void mapPdo(std::uint8_t n, std::uint16_t comm, std::uint16_t map, std::uint32_t cob_id,
              std::initializer_list<std::uint32_t> entries, std::uint8_t type,
              std::uint16_t timer) {
    EXPECT_EQ(write(n, comm, 1, cob_id | od::kPdoInvalid, 4), 0u);
    EXPECT_EQ(write(n, map, 0, 0, 1), 0u);
    std::uint8_t sub = 1;
    for (const std::uint32_t e : entries) EXPECT_EQ(write(n, map, sub++, e, 4), 0u);
    EXPECT_EQ(write(n, map, 0, static_cast<std::uint32_t>(entries.size()), 1), 0u);
    EXPECT_EQ(write(n, comm, 2, type, 1), 0u);
    if (comm != od::kRpdo1Communication) {
      EXPECT_EQ(write(n, comm, 5, timer, 2), 0u);
    }
    EXPECT_EQ(write(n, comm, 1, cob_id, 4), 0u);
  }

  void startAll() {
    send(canopen::nmt(NmtCommand::kStart, 0));
    step();
    for (int w = 0; w < 4; ++w) ASSERT_EQ(drives_.nmtState(w), NmtState::kOperational);
  }

  void rpdo(std::uint8_t n, std::uint16_t controlword, std::int32_t target = 0) {
    send(canopen::rpdo1(n, controlword, target));
    step();
  }

  /// Shutdown, switch on, enable operation (RPDO type 0xFF).
  void enable(std::uint8_t n, std::int32_t target = 0) {
    rpdo(n, cw::kShutdown);
    rpdo(n, cw::kSwitchOn);
    rpdo(n, cw::kEnableOperation, target);
    ASSERT_EQ(drives_.powerState(n - 1), PowerState::kOperationEnabled);
  }

  /// The last TPDO1 of node n (default mapping).
  bool lastTpdo1(std::uint8_t n, std::uint16_t& sw, std::int32_t& velocity) const {
    const std::vector<Rx> t = framesWithId(canopen::kTpdo1Base + n);
    return !t.empty() && canopen::parseTpdo1(t.back().f, sw, velocity);
  }

  void heartbeatFromMaster() { send(canopen::heartbeat(kMaster, NmtState::kOperational)); }

  MemoryCanBus bus_;
  IdealWheels wheels_;
  Cia402Drives drives_;
  hal::Nanoseconds now_ = 0;
  std::vector<Rx> log_;
  bool record_ = true;
};

// --- NMT, boot-up, heartbeat ---

TEST_F(Cia402DrivesTest, BootUpFramesAfterPowerOn) {
  step();  // power-on at t = 0
  Sdo early;
  early.kind = SdoKind::kUploadRequest;
  early.index = od::kDeviceType;
  send(canopen::sdoRequest(1, early));  // a node that is still initialising answers nothing
  step(9);
  EXPECT_TRUE(log_.empty());
  for (int w = 0; w < 4; ++w) {
    EXPECT_EQ(drives_.nmtState(w), NmtState::kBootUp);
    EXPECT_EQ(drives_.powerState(w), PowerState::kNotReadyToSwitchOn);
  }
  step();  // t = 10 ms: the boot-up frames
  ASSERT_EQ(log_.size(), 4u);
  for (int w = 0; w < 4; ++w) {
    EXPECT_EQ(log_[std::size_t(w)].t, 10 * hal::kMillisecond);
    EXPECT_EQ(log_[std::size_t(w)].f.id, canopen::kHeartbeatBase + nodeOfWheel(w));
    EXPECT_EQ(log_[std::size_t(w)].f.dlc, 1);
    EXPECT_EQ(log_[std::size_t(w)].f.data[0], 0x00);
    EXPECT_EQ(drives_.nmtState(w), NmtState::kPreOperational);
    EXPECT_EQ(drives_.powerState(w), PowerState::kSwitchOnDisabled);  // transition 1
  }
}

TEST_F(Cia402DrivesTest, BootsAgainAfterEachNmtReset) {
  boot();
  EXPECT_EQ(write(1, od::kProducerHeartbeat, 0, 50, 2), 0u);
  EXPECT_EQ(write(1, od::kProfileAcceleration, 0, 1234, 4), 0u);

  // reset communication of node 1 only: boot-up after boot_delay, communication objects back
  std::size_t mark = log_.size();
  hal::Nanoseconds sent = now_;
  send(canopen::nmt(NmtCommand::kResetCommunication, 1));
  step();
  EXPECT_EQ(drives_.nmtState(0), NmtState::kBootUp);
  EXPECT_EQ(drives_.nmtState(1), NmtState::kPreOperational);
  step(15);
  std::vector<Rx> hb = framesWithId(0x701, mark);
  ASSERT_EQ(hb.size(), 1u);
  EXPECT_EQ(hb[0].t, sent + 10 * hal::kMillisecond);
  EXPECT_EQ(hb[0].f.data[0], 0x00);
  EXPECT_TRUE(framesWithId(0x702, mark).empty());
  EXPECT_EQ(readValue(1, od::kProducerHeartbeat), 0u);       // communication object: default
  EXPECT_EQ(readValue(1, od::kProfileAcceleration), 1234u);  // application object: kept

  // reset node to all: every node boots, application objects back too
  mark = log_.size();
  sent = now_;
  send(canopen::nmt(NmtCommand::kResetNode, 0));
  step(12);
  for (int w = 0; w < 4; ++w) {
    hb = framesWithId(canopen::kHeartbeatBase + nodeOfWheel(w), mark);
    ASSERT_EQ(hb.size(), 1u);
    EXPECT_EQ(hb[0].t, sent + 10 * hal::kMillisecond);
  }
  EXPECT_EQ(readValue(1, od::kProfileAcceleration), Cia402Drives::kDefaultAcceleration);

  // wrong DLC, another node: ignored
  mark = log_.size();
  can::Frame bad = canopen::nmt(NmtCommand::kResetNode, 1);
  bad.dlc = 3;
  send(bad);
  send(canopen::nmt(NmtCommand::kResetNode, 9));
  step(20);
  EXPECT_TRUE(framesWithId(0x701, mark).empty());
  EXPECT_EQ(drives_.counters(0).ignored, 1u);
}

TEST_F(Cia402DrivesTest, NmtStartStopAndHeartbeatProducer) {
  boot();
  const std::size_t mark = log_.size();
  EXPECT_EQ(write(1, od::kProducerHeartbeat, 0, 50, 2), 0u);
  const hal::Nanoseconds written = now_ - hal::kMillisecond;
  step(120);
  std::vector<Rx> hb = framesWithId(0x701, mark);
  ASSERT_EQ(hb.size(), 2u);
  EXPECT_EQ(hb[0].t, written + 50 * hal::kMillisecond);
  EXPECT_EQ(hb[1].t, written + 100 * hal::kMillisecond);
  EXPECT_EQ(hb[0].f.data[0], 0x7F);

  startAll();  // a state change is announced at once
  hb = framesWithId(0x701, mark);
  ASSERT_EQ(hb.size(), 3u);
  EXPECT_EQ(hb[2].f.data[0], 0x05);
  EXPECT_EQ(hb[2].t, now_ - hal::kMillisecond);
  step(50);
  hb = framesWithId(0x701, mark);
  ASSERT_EQ(hb.size(), 4u);
  EXPECT_EQ(hb[3].t - hb[2].t, 50 * hal::kMillisecond);
  EXPECT_EQ(hb[3].f.data[0], 0x05);

  send(canopen::nmt(NmtCommand::kStop, 1));
  step();
  EXPECT_EQ(drives_.nmtState(0), NmtState::kStopped);
  EXPECT_EQ(drives_.nmtState(1), NmtState::kOperational);
  EXPECT_EQ(framesWithId(0x701, mark).back().f.data[0], 0x04);
  bool answered = true;
  Sdo r;
  r.kind = SdoKind::kUploadRequest;
  r.index = od::kDeviceType;
  exchange(1, r, &answered);  // no SDO in stopped
  EXPECT_FALSE(answered);

  send(canopen::nmt(NmtCommand::kEnterPreOperational, 1));
  step();
  EXPECT_EQ(drives_.nmtState(0), NmtState::kPreOperational);
  EXPECT_EQ(framesWithId(0x701, mark).back().f.data[0], 0x7F);
}

// --- SDO server ---

TEST_F(Cia402DrivesTest, SdoReadsTheIdentityObjects) {
  boot();
  std::uint32_t v = 0;
  std::uint8_t size = 0;
  EXPECT_EQ(read(1, od::kDeviceType, 0, v, &size), 0u);
  EXPECT_EQ(v, 0x00020192u);
  EXPECT_EQ(size, 4);
  EXPECT_EQ(read(2, 0x6502, 0, v), 0u);
  EXPECT_EQ(v, (1u << 2) | (1u << 8));
  EXPECT_EQ(read(3, od::kConsumerHeartbeat, 0, v, &size), 0u);
  EXPECT_EQ(v, 1u);
  EXPECT_EQ(size, 1);
  EXPECT_EQ(read(4, od::kStatusword, 0, v, &size), 0u);
  EXPECT_EQ(v, 0x0240u);  // switch on disabled, remote
  EXPECT_EQ(size, 2);
  EXPECT_EQ(readValue(1, od::kTpdo1Communication, 1), 0x181u);  // defaults of §2.1
  EXPECT_EQ(readValue(1, od::kTpdo1Communication, 2), 0xFFu);
  EXPECT_EQ(readValue(1, od::kTpdo1Communication, 5), 0u);
  EXPECT_EQ(readValue(2, od::kTpdo2Communication, 1), 0x282u);
  EXPECT_EQ(readValue(3, od::kRpdo1Communication, 1), 0x203u);
  EXPECT_EQ(readValue(1, od::kRpdo1Mapping, 0), 2u);
  EXPECT_EQ(readValue(1, od::kRpdo1Mapping, 2), 0x60FF0020u);
  EXPECT_EQ(readValue(1, od::kTpdo1Mapping, 1), 0x60410010u);
  EXPECT_EQ(readValue(1, od::kTpdo2Mapping, 1), 0x60640020u);
}

TEST_F(Cia402DrivesTest, EveryAbortCodeFromAWrongAccess) {
  boot();
  int aborts = 0;
  const auto expectAbort = [&](std::uint32_t got, std::uint32_t want) {
    EXPECT_EQ(got, want) << std::hex << "got 0x" << got << " want 0x" << want;
    ++aborts;
  };
  std::uint32_t v = 0;

  // segmented download initiate (0x21): expedited only
  can::Frame segmented = canopen::sdoRequest(1, Sdo{});
  segmented.data = {0x21, 0x40, 0x60, 0x00, 0x0A, 0, 0, 0};
  std::size_t mark = log_.size();
  send(segmented);
  step();
  std::vector<Rx> a = framesWithId(0x581, mark);
  ASSERT_EQ(a.size(), 1u);
  Sdo abort;
  ASSERT_TRUE(canopen::parseSdo(a[0].f, false, abort));
  EXPECT_EQ(abort.kind, SdoKind::kAbort);
  EXPECT_EQ(abort.index, od::kControlword);
  expectAbort(abort.value, canopen::sdo::kBadCommand);

  expectAbort(read(1, 0x2000, 0, v), canopen::sdo::kNoObject);
  expectAbort(write(1, 0x2000, 0, 1, 4), canopen::sdo::kNoObject);
  expectAbort(read(1, od::kControlword, 1, v), canopen::sdo::kNoSubIndex);
  expectAbort(write(1, od::kConsumerHeartbeat, 2, 0, 4), canopen::sdo::kNoSubIndex);
  expectAbort(read(1, od::kTpdo1Communication, 3, v), canopen::sdo::kNoSubIndex);
  expectAbort(read(1, od::kTpdo1Mapping, 9, v), canopen::sdo::kNoSubIndex);
  expectAbort(write(1, od::kStatusword, 0, 0, 2), canopen::sdo::kReadOnly);
  expectAbort(write(1, od::kDeviceType, 0, 0, 4), canopen::sdo::kReadOnly);
  expectAbort(write(1, od::kModesOfOperationDisplay, 0, 3, 1), canopen::sdo::kReadOnly);
  expectAbort(write(1, od::kConsumerHeartbeat, 0, 1, 1), canopen::sdo::kReadOnly);
  expectAbort(write(1, od::kModesOfOperation, 0, 3, 2), canopen::sdo::kLengthMismatch);
  expectAbort(write(1, od::kControlword, 0, 6, 4), canopen::sdo::kLengthMismatch);
  expectAbort(write(1, od::kProducerHeartbeat, 0, 50, 4), canopen::sdo::kLengthMismatch);
  expectAbort(write(1, od::kModesOfOperation, 0, 1, 1), canopen::sdo::kInvalidValue);
  expectAbort(write(1, od::kAbortConnectionOption, 0, 4, 2), canopen::sdo::kInvalidValue);
  expectAbort(write(1, od::kAbortConnectionOption, 0, 0xFFFF, 2),
              canopen::sdo::kInvalidValue);  // −1
  expectAbort(write(1, od::kQuickStopOption, 0, 9, 2), canopen::sdo::kInvalidValue);
  EXPECT_EQ(write(1, od::kQuickStopOption, 0, 8, 2), 0u);
  EXPECT_EQ(write(1, od::kAbortConnectionOption, 0, 0, 2), 0u);

  // PDO objects
  expectAbort(write(1, od::kTpdo1Mapping, 0, 0, 1), canopen::sdo::kRefusedInState);  // valid
  expectAbort(write(1, od::kTpdo1Mapping, 1, 0x60640020, 4), canopen::sdo::kRefusedInState);
  expectAbort(write(1, od::kTpdo1Communication, 1, 0x191, 4),
              canopen::sdo::kInvalidValue);  // id while valid
  expectAbort(write(1, od::kTpdo1Communication, 2, 0, 1), canopen::sdo::kInvalidValue);
  expectAbort(write(1, od::kRpdo1Communication, 2, 250, 1), canopen::sdo::kInvalidValue);
  expectAbort(write(1, od::kTpdo1Communication, 1, 0x20000181, 4),
              canopen::sdo::kInvalidValue);  // 29-bit
  EXPECT_EQ(write(1, od::kTpdo1Communication, 1, 0x80000181, 4), 0u);
  expectAbort(write(1, od::kTpdo1Mapping, 1, 0x60640020, 4),
              canopen::sdo::kRefusedInState);  // sub 0 ≠ 0
  EXPECT_EQ(write(1, od::kTpdo1Mapping, 0, 0, 1), 0u);
  expectAbort(write(1, od::kTpdo1Mapping, 1, 0x60830020, 4),
              canopen::sdo::kCannotMap);  // not mappable
  expectAbort(write(1, od::kTpdo1Mapping, 1, 0x60410020, 4),
              canopen::sdo::kCannotMap);  // wrong length
  expectAbort(write(1, od::kTpdo1Mapping, 1, 0x60400010, 4),
              canopen::sdo::kCannotMap);  // RPDO object
  expectAbort(write(1, od::kTpdo1Mapping, 1, 0x20000020, 4),
              canopen::sdo::kCannotMap);  // no object
  EXPECT_EQ(write(1, od::kTpdo1Mapping, 1, 0x606C0020, 4), 0u);
  EXPECT_EQ(write(1, od::kTpdo1Mapping, 2, 0x60640020, 4), 0u);
  EXPECT_EQ(write(1, od::kTpdo1Mapping, 3, 0x606C0020, 4), 0u);
  expectAbort(write(1, od::kTpdo1Mapping, 0, 3, 1), 0x06040042u);  // 96 bits
  expectAbort(write(1, od::kTpdo1Mapping, 0, 9, 1), 0x06040042u);
  EXPECT_EQ(write(1, od::kRpdo1Communication, 1, 0x80000201, 4), 0u);
  EXPECT_EQ(write(1, od::kRpdo1Mapping, 0, 0, 1), 0u);
  expectAbort(write(1, od::kRpdo1Mapping, 1, 0x60410010, 4),
              canopen::sdo::kCannotMap);  // TPDO object

  EXPECT_EQ(drives_.counters(0).sdo_aborts, static_cast<std::uint64_t>(aborts));

  // an abort from the client gets no answer
  Sdo client_abort;
  client_abort.kind = SdoKind::kAbort;
  client_abort.index = od::kControlword;
  client_abort.value = canopen::sdo::kGeneralError;
  mark = log_.size();
  send(canopen::sdoRequest(1, client_abort));
  step();
  EXPECT_TRUE(framesWithId(0x581, mark).empty());
}

TEST_F(Cia402DrivesTest, ModeDisplayShowsTheModeOnlyAfterTheDelay) {
  boot();
  EXPECT_EQ(static_cast<std::int8_t>(readValue(1, od::kModesOfOperationDisplay)), 0);
  const hal::Nanoseconds written = now_;
  EXPECT_EQ(write(1, od::kModesOfOperation, 0, 9, 1), 0u);
  EXPECT_EQ(static_cast<std::int8_t>(readValue(1, od::kModesOfOperation)), 9);
  hal::Nanoseconds shown = -1;
  for (int i = 0; i < 20 && shown < 0; ++i) {
    const hal::Nanoseconds asked = now_;
    if (static_cast<std::int8_t>(readValue(1, od::kModesOfOperationDisplay)) == 9) shown = asked;
  }
  EXPECT_EQ(shown, written + 5 * hal::kMillisecond);
  EXPECT_EQ(drives_.modeDisplay(0), 9);
  EXPECT_EQ(drives_.modeDisplay(1), 0);
}

// --- PDOs ---

TEST_F(Cia402DrivesTest, PdoRemappingFollowsTheConfiguredLayout) {
  boot();
  // TPDO1: position first, then the statusword, every 10 ms
  mapPdo(1, od::kTpdo1Communication, od::kTpdo1Mapping, 0x181,
         {od::mapping(od::kPositionActual, 0, 32), od::mapping(od::kStatusword, 0, 16)}, 0xFF, 10);
  // RPDO1: the target velocity only
  mapPdo(1, od::kRpdo1Communication, od::kRpdo1Mapping, 0x201,
         {od::mapping(od::kTargetVelocity, 0, 32)}, 0xFF, 0);
  std::size_t mark = log_.size();
  step(30);
  EXPECT_TRUE(framesWithId(0x181, mark).empty());  // no PDO before operational
  startAll();
  mark = log_.size();
  step(30);
  const std::vector<Rx> t = framesWithId(0x181, mark);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[1].t - t[0].t, 10 * hal::kMillisecond);
  const std::array<std::uint8_t, 2> bits{32, 16};
  std::array<std::uint32_t, 2> values{};
  ASSERT_TRUE(canopen::parsePdo(t[0].f, bits, values));
  EXPECT_EQ(values[1], 0x0240u);                   // statusword in bytes 4–5
  EXPECT_TRUE(framesWithId(0x182, mark).empty());  // other nodes: event timer 0, nothing

  // the 6-byte default RPDO no longer fits: ignored; the 4-byte one is taken
  const std::uint64_t ignored = drives_.counters(0).ignored;
  rpdo(1, cw::kShutdown, 777);
  EXPECT_EQ(drives_.counters(0).ignored, ignored + 1);
  EXPECT_EQ(drives_.powerState(0), PowerState::kSwitchOnDisabled);
  const std::array<std::uint8_t, 1> rbits{32};
  const std::array<std::uint32_t, 1> rvalues{4321};
  send(canopen::pdo(0x201, rbits, rvalues));
  step();
  EXPECT_EQ(drives_.counters(0).rpdos, 1u);
  EXPECT_EQ(readValue(1, od::kTargetVelocity), 4321u);
}

TEST_F(Cia402DrivesTest, FramesWithAWrongDlcOrInTheWrongStateAreIgnored) {
  boot();
  rpdo(1, cw::kShutdown);  // pre-operational: no PDO
  EXPECT_EQ(drives_.powerState(0), PowerState::kSwitchOnDisabled);
  startAll();
  can::Frame f = canopen::rpdo1(1, cw::kShutdown, 0);
  f.dlc = 5;
  send(f);
  f = canopen::sdoRequest(1, Sdo{});
  f.dlc = 7;
  const std::size_t mark = log_.size();
  send(f);
  can::Frame sync = canopen::sync();
  sync.dlc = 1;
  send(sync);
  step();
  EXPECT_EQ(drives_.powerState(0), PowerState::kSwitchOnDisabled);
  EXPECT_TRUE(framesWithId(0x581, mark).empty());
  EXPECT_EQ(drives_.counters(0).ignored, 4u);
  EXPECT_EQ(drives_.counters(0).rpdos, 0u);
}

// --- CiA 402 power state machine ---

TEST_F(Cia402DrivesTest, PowerStateMachineTransitions) {
  boot();
  configure(1, canopen::kModeProfileVelocity);
  EXPECT_EQ(write(1, od::kQuickStopOption, 0, 6, 2), 0u);  // quick stop active stays
  startAll();
  const auto state = [&] { return drives_.powerState(0); };
  const auto sw = [&] { return static_cast<std::uint16_t>(readValue(1, od::kStatusword)); };

  EXPECT_EQ(sw(), 0x0240);
  rpdo(1, 0x0086);  // bit 7 set: no command
  EXPECT_EQ(state(), PowerState::kSwitchOnDisabled);
  rpdo(1, cw::kSwitchOn);  // not a transition from switch on disabled
  EXPECT_EQ(state(), PowerState::kSwitchOnDisabled);
  rpdo(1, cw::kShutdown);  // 2
  EXPECT_EQ(state(), PowerState::kReadyToSwitchOn);
  EXPECT_EQ(sw(), 0x0231);
  rpdo(1, cw::kSwitchOn);  // 3
  EXPECT_EQ(state(), PowerState::kSwitchedOn);
  EXPECT_EQ(sw(), 0x0233);
  rpdo(1, cw::kEnableOperation);  // 4
  EXPECT_EQ(state(), PowerState::kOperationEnabled);
  EXPECT_EQ(sw(), 0x0637);  // target (0) reached
  EXPECT_EQ(canopen::decodeStatusword(sw()), PowerState::kOperationEnabled);
  rpdo(1, cw::kSwitchOn);  // 5
  EXPECT_EQ(state(), PowerState::kSwitchedOn);
  rpdo(1, cw::kShutdown);  // 6
  EXPECT_EQ(state(), PowerState::kReadyToSwitchOn);
  rpdo(1, cw::kDisableVoltage);  // 7
  EXPECT_EQ(state(), PowerState::kSwitchOnDisabled);
  rpdo(1, cw::kShutdown);
  rpdo(1, cw::kQuickStop);  // 7 by quick stop
  EXPECT_EQ(state(), PowerState::kSwitchOnDisabled);
  rpdo(1, cw::kShutdown);
  rpdo(1, cw::kEnableOperation);  // 3 + 4 at once
  EXPECT_EQ(state(), PowerState::kOperationEnabled);
  rpdo(1, cw::kShutdown);  // 8
  EXPECT_EQ(state(), PowerState::kReadyToSwitchOn);
  rpdo(1, cw::kEnableOperation);
  rpdo(1, cw::kDisableVoltage);  // 9
  EXPECT_EQ(state(), PowerState::kSwitchOnDisabled);
  rpdo(1, cw::kShutdown);
  rpdo(1, cw::kSwitchOn);
  rpdo(1, cw::kQuickStop);  // 10
  EXPECT_EQ(state(), PowerState::kSwitchOnDisabled);
  enable(1);
  rpdo(1, cw::kQuickStop);  // 11
  EXPECT_EQ(state(), PowerState::kQuickStopActive);
  EXPECT_EQ(canopen::decodeStatusword(sw()), PowerState::kQuickStopActive);
  rpdo(1, cw::kShutdown);  // nothing from quick stop active
  EXPECT_EQ(state(), PowerState::kQuickStopActive);
  rpdo(1, cw::kEnableOperation);  // 16 (0x605A = 6)
  EXPECT_EQ(state(), PowerState::kOperationEnabled);
  rpdo(1, cw::kQuickStop);
  rpdo(1, cw::kDisableVoltage);  // 12
  EXPECT_EQ(state(), PowerState::kSwitchOnDisabled);
  EXPECT_EQ(drives_.counters(0).quick_stops, 2u);

  // 13, 14, 15 and the rising edge of bit 7
  enable(1);
  drives_.raiseFault(0, 0x5530);  // 13
  EXPECT_EQ(state(), PowerState::kFaultReactionActive);
  step();  // stopped already: 14
  EXPECT_EQ(state(), PowerState::kFault);
  EXPECT_EQ(canopen::decodeStatusword(sw()), PowerState::kFault);
  rpdo(1, cw::kShutdown);  // no command leaves fault but the reset
  EXPECT_EQ(state(), PowerState::kFault);
  rpdo(1, cw::kFaultReset);  // 15 on the rising edge
  EXPECT_EQ(state(), PowerState::kSwitchOnDisabled);
  drives_.raiseFault(0, 0x5530);
  step();
  rpdo(1, cw::kFaultReset);  // bit 7 still high: no second reset
  EXPECT_EQ(state(), PowerState::kFault);
  EXPECT_EQ(write(1, od::kControlword, 0, cw::kFaultReset, 2), 0u);  // by SDO, still high
  EXPECT_EQ(state(), PowerState::kFault);
  rpdo(1, cw::kDisableVoltage);
  rpdo(1, cw::kFaultReset);
  EXPECT_EQ(state(), PowerState::kSwitchOnDisabled);
  // the controlword by SDO runs the same machine
  EXPECT_EQ(write(1, od::kControlword, 0, cw::kShutdown, 2), 0u);
  EXPECT_EQ(state(), PowerState::kReadyToSwitchOn);
}

// --- velocity modes ---

TEST_F(Cia402DrivesTest, ProfileVelocityRampsWithTheProfileAccelerationAndDeceleration) {
  boot();
  configure(1, canopen::kModeProfileVelocity);
  startAll();
  enable(1);
  constexpr std::int32_t kTarget = 20000;  // units: ≈ 1.53 rad/s
  rpdo(1, cw::kEnableOperation, kTarget);  // read at this step: the first ramp step
  const double per_ms = kAccel * 1e-3;
  EXPECT_NEAR(drives_.commandedSpeed(0), per_ms / kUnits, 1e-12);
  double last = drives_.commandedSpeed(0);
  int steps = 1;
  while (drives_.commandedSpeed(0) * kUnits < kTarget - 1e-6 && steps < 1000) {
    step();
    ++steps;
    EXPECT_NEAR((drives_.commandedSpeed(0) - last) * kUnits,
                std::min(per_ms, kTarget - last * kUnits), 1e-6);
    last = drives_.commandedSpeed(0);
  }
  EXPECT_EQ(steps, static_cast<int>(kTarget / per_ms));
  EXPECT_NEAR(wheels_.speeds()[0], kTarget / kUnits, 1e-9);
  EXPECT_EQ(wheels_.speeds()[1], 0.0);
  step(5);
  std::uint16_t status = 0;
  std::int32_t velocity = 0;
  ASSERT_TRUE(lastTpdo1(1, status, velocity));
  EXPECT_EQ(velocity, kTarget);   // in units
  EXPECT_NE(status & 0x0400, 0);  // target reached
  EXPECT_EQ(static_cast<std::int32_t>(readValue(1, od::kVelocityActual)), kTarget);

  // halfway ramp down: TPDO velocity follows the measured speed in units
  rpdo(1, cw::kEnableOperation, 0);
  step(99);  // 100 ms at 50000 units/s² = 5000 units
  EXPECT_NEAR(drives_.commandedSpeed(0) * kUnits, kTarget - 5000.0, 1e-6);
  step(1);
  ASSERT_TRUE(lastTpdo1(1, status, velocity));  // one of the last 5 ms
  EXPECT_EQ((kTarget - velocity) % 50, 0);
  EXPECT_GE(velocity, kTarget - 5000 - 50);
  EXPECT_LE(velocity, kTarget - 5000 + 200);
  EXPECT_EQ(status & 0x0400, 0);
  step(400);
  EXPECT_EQ(drives_.commandedSpeed(0), 0.0);

  // halt (bit 8) ramps to 0 as well, without leaving operation enabled
  rpdo(1, cw::kEnableOperation, kTarget);
  step(300);
  rpdo(1, cw::kEnableOperation | 0x0100, kTarget);
  step(450);
  EXPECT_EQ(drives_.commandedSpeed(0), 0.0);
  EXPECT_EQ(drives_.powerState(0), PowerState::kOperationEnabled);
}

TEST_F(Cia402DrivesTest, CyclicSynchronousVelocityTakesTheTargetAtEachSync) {
  boot();
  configure(1, canopen::kModeCyclicSynchronousVelocity);
  EXPECT_EQ(write(1, od::kTpdo2Communication, 2, 2, 1), 0u);  // TPDO2 on every second SYNC
  startAll();
  step(10);
  EXPECT_TRUE(framesWithId(0x181).empty());  // TPDOs on SYNC only
  // RPDO type 1: the controlword too is applied at the next SYNC
  rpdo(1, cw::kShutdown);
  EXPECT_EQ(drives_.powerState(0), PowerState::kSwitchOnDisabled);
  send(canopen::sync());
  step();
  EXPECT_EQ(drives_.powerState(0), PowerState::kReadyToSwitchOn);
  rpdo(1, cw::kSwitchOn);
  send(canopen::sync());
  step();
  rpdo(1, cw::kEnableOperation);
  send(canopen::sync());
  step();
  ASSERT_EQ(drives_.powerState(0), PowerState::kOperationEnabled);

  constexpr std::int32_t kTarget = -30000;
  rpdo(1, cw::kEnableOperation, kTarget);
  step(3);
  EXPECT_EQ(drives_.commandedSpeed(0), 0.0);  // not before the SYNC
  const std::size_t mark = log_.size();
  send(canopen::sync());
  step();
  EXPECT_DOUBLE_EQ(drives_.commandedSpeed(0), kTarget / kUnits);  // no ramp
  const hal::Nanoseconds start_time = now_;
  const auto start_position = static_cast<std::int32_t>(readValue(1, od::kPositionActual));
  for (int cycle = 0; cycle < 20; ++cycle) {  // 5 ms cycle: SYNC, RPDO
    send(canopen::sync());
    send(canopen::rpdo1(1, cw::kEnableOperation, kTarget));
    step(5);
  }
  const std::vector<Rx> t1 = framesWithId(0x181, mark);
  const std::vector<Rx> t2 = framesWithId(0x281, mark);
  EXPECT_EQ(t1.size(), 21u);  // one per SYNC (type 1)
  EXPECT_EQ(t2.size(), 11u);  // every second SYNC (type 2): the 4th, 6th, …, 24th since the start
  std::uint16_t status = 0;
  std::int32_t velocity = 0;
  ASSERT_TRUE(canopen::parseTpdo1(t1.back().f, status, velocity));
  EXPECT_EQ(velocity, kTarget);
  std::int32_t position = 0;
  ASSERT_TRUE(canopen::parseTpdo2(t2.back().f, position));
  const double elapsed = hal::toSeconds(t2.back().t - start_time);
  EXPECT_NEAR(position - start_position, kTarget * elapsed, std::abs(kTarget) * 2e-3);  // ±2 ms
  EXPECT_EQ(drives_.modeDisplay(0), 9);
}

TEST_F(Cia402DrivesTest, QuickStopRampsWithItsDecelerationThenFollowsTheOption) {
  boot();
  for (std::uint8_t n = 1; n <= 4; ++n) configure(n, canopen::kModeProfileVelocity);
  EXPECT_EQ(write(2, od::kQuickStopOption, 0, 6, 2), 0u);
  EXPECT_EQ(write(3, od::kQuickStopOption, 0, 0, 2), 0u);
  EXPECT_EQ(write(4, od::kQuickStopOption, 0, 1, 2), 0u);
  startAll();
  constexpr std::int32_t kTarget = 40000;
  for (std::uint8_t n = 1; n <= 4; ++n) enable(n, kTarget);
  step(500);
  for (int w = 0; w < 4; ++w) ASSERT_NEAR(drives_.commandedSpeed(w) * kUnits, kTarget, 1e-6);

  for (std::uint8_t n = 1; n <= 4; ++n) send(canopen::rpdo1(n, cw::kQuickStop, kTarget));
  step();
  const double qs_per_ms = kQuickDecel * 1e-3;
  EXPECT_NEAR(drives_.commandedSpeed(0) * kUnits, kTarget - qs_per_ms, 1e-6);  // 0x6085
  EXPECT_NEAR(drives_.commandedSpeed(1) * kUnits, kTarget - qs_per_ms, 1e-6);
  EXPECT_EQ(drives_.powerState(2), PowerState::kSwitchOnDisabled);  // option 0: at once
  EXPECT_EQ(drives_.commandedSpeed(2), 0.0);
  EXPECT_NEAR(drives_.commandedSpeed(3) * kUnits, kTarget - kDecel * 1e-3,
              1e-6);  // option 1: 0x6084
  step(static_cast<int>(kTarget / qs_per_ms) - 2);
  EXPECT_EQ(drives_.powerState(0), PowerState::kQuickStopActive);  // not yet stopped
  EXPECT_GT(drives_.commandedSpeed(0), 0.0);
  step();
  EXPECT_EQ(drives_.commandedSpeed(0), 0.0);
  EXPECT_EQ(drives_.powerState(0), PowerState::kSwitchOnDisabled);  // option 2
  EXPECT_EQ(drives_.powerState(1), PowerState::kQuickStopActive);   // option 6: stays
  EXPECT_EQ(drives_.commandedSpeed(1), 0.0);
  EXPECT_EQ(drives_.powerState(3), PowerState::kQuickStopActive);  // option 1: still ramping
  step(800);
  EXPECT_EQ(drives_.powerState(3), PowerState::kSwitchOnDisabled);
  EXPECT_EQ(drives_.powerState(1), PowerState::kQuickStopActive);
  std::uint16_t status = 0;
  std::int32_t velocity = 0;
  ASSERT_TRUE(lastTpdo1(2, status, velocity));
  EXPECT_EQ(status & 0x6F, 0x07);
  EXPECT_NE(status & 0x0400, 0);           // stopped
  rpdo(2, cw::kEnableOperation, kTarget);  // 16: and it ramps up again
  EXPECT_EQ(drives_.powerState(1), PowerState::kOperationEnabled);
  EXPECT_NEAR(drives_.commandedSpeed(1) * kUnits, kAccel * 1e-3, 1e-6);
  for (int w = 0; w < 4; ++w) EXPECT_EQ(drives_.counters(w).quick_stops, 1u);
}

// --- supervision ---

TEST_F(Cia402DrivesTest, ConsumerHeartbeatTimeoutSendsEmcyAndQuickStops) {
  boot();
  configure(1, canopen::kModeProfileVelocity);
  configure(2, canopen::kModeProfileVelocity);
  EXPECT_EQ(write(2, od::kAbortConnectionOption, 0, 1, 2), 0u);  // node 2: fault
  startAll();
  enable(1, 20000);
  enable(2, 20000);
  step(600);  // no master heartbeat yet: no supervision
  EXPECT_TRUE(framesWithId(0x81).empty());
  EXPECT_EQ(drives_.counters(0).heartbeat_timeouts, 0u);
  EXPECT_EQ(drives_.powerState(0), PowerState::kOperationEnabled);

  hal::Nanoseconds last = 0;
  for (int i = 0; i < 10; ++i) {
    last = now_;
    heartbeatFromMaster();
    step(20);
  }
  EXPECT_TRUE(framesWithId(0x81).empty());
  const std::size_t mark = log_.size();
  step(200);  // the master went silent at `last`
  std::vector<Rx> emcy = framesWithId(0x81, mark);
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_EQ(emcy[0].t, last + 101 * hal::kMillisecond);  // more than 100 ms without one
  std::uint16_t code = 0;
  std::uint8_t reg = 0;
  ASSERT_TRUE(canopen::parseEmcy(emcy[0].f, code, reg));
  EXPECT_EQ(code, 0x8130);
  EXPECT_EQ(reg, 0x11);  // generic + communication
  EXPECT_EQ(drives_.counters(0).heartbeat_timeouts, 1u);
  EXPECT_EQ(drives_.counters(0).quick_stops, 1u);
  EXPECT_EQ(drives_.powerState(0), PowerState::kSwitchOnDisabled);  // 0x605A = 2, stopped in ~50 ms
  EXPECT_EQ(drives_.commandedSpeed(0), 0.0);
  EXPECT_EQ(drives_.errorRegister(0), 0x11);
  // node 2, 0x6007 = 1: fault
  emcy = framesWithId(0x82, mark);
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_EQ(drives_.powerState(1), PowerState::kFault);
  EXPECT_EQ(readValue(2, od::kErrorCode), 0x8130u);

  // the heartbeat comes back: the error is over (EMCY 0x0000)
  const std::size_t back = log_.size();
  heartbeatFromMaster();
  step();
  emcy = framesWithId(0x81, back);
  ASSERT_EQ(emcy.size(), 1u);
  ASSERT_TRUE(canopen::parseEmcy(emcy[0].f, code, reg));
  EXPECT_EQ(code, 0x0000);
  EXPECT_EQ(reg, 0x00);
  EXPECT_EQ(drives_.errorRegister(0), 0);
  EXPECT_EQ(drives_.counters(0).emcy_sent, 2u);
}

TEST_F(Cia402DrivesTest, LeavingOperationalWhileEnabledRunsTheAbortConnectionOption) {
  boot();
  configure(1, canopen::kModeProfileVelocity);  // 0x6007 = 3, 0x605A = 2
  configure(2, canopen::kModeProfileVelocity);
  EXPECT_EQ(write(2, od::kAbortConnectionOption, 0, 0, 2), 0u);  // node 2: no reaction
  startAll();
  enable(1, 20000);
  enable(2, 20000);
  step(300);
  send(canopen::nmt(NmtCommand::kStop, 0));
  step();
  EXPECT_EQ(drives_.powerState(0), PowerState::kQuickStopActive);
  EXPECT_EQ(drives_.powerState(1), PowerState::kOperationEnabled);
  step(60);
  EXPECT_EQ(drives_.powerState(0), PowerState::kSwitchOnDisabled);
  EXPECT_NEAR(drives_.commandedSpeed(1) * kUnits, 20000.0, 1e-6);  // still running, and no PDO
  // a reset communication (the master's bring-up) with the drive still enabled: the same
  send(canopen::nmt(NmtCommand::kStart, 0));
  step();
  EXPECT_EQ(write(2, od::kAbortConnectionOption, 0, 3, 2), 0u);
  send(canopen::nmt(NmtCommand::kResetCommunication, 2));
  step();
  EXPECT_EQ(drives_.powerState(1), PowerState::kQuickStopActive);
}

// --- fault injection ---

TEST_F(Cia402DrivesTest, SilenceMakesADeadNode) {
  boot();
  EXPECT_EQ(write(1, od::kProducerHeartbeat, 0, 10, 2), 0u);
  drives_.silence(0, true);
  std::size_t mark = log_.size();
  bool answered = true;
  Sdo r;
  r.kind = SdoKind::kUploadRequest;
  r.index = od::kDeviceType;
  exchange(1, r, &answered);
  EXPECT_FALSE(answered);
  send(canopen::nmt(NmtCommand::kStart, 1));
  step(50);
  EXPECT_TRUE(framesWithId(0x701, mark).empty());
  EXPECT_EQ(drives_.nmtState(0), NmtState::kPreOperational);  // it did not hear the start
  EXPECT_EQ(readValue(2, od::kDeviceType), 0x00020192u);      // the others live
  drives_.silence(0, false);
  mark = log_.size();
  step(20);
  EXPECT_EQ(framesWithId(0x701, mark).size(), 2u);
  EXPECT_EQ(readValue(1, od::kDeviceType), 0x00020192u);
}

TEST_F(Cia402DrivesTest, RaiseFaultSendsEmcyStopsTheWheelAndResetsByTheRisingEdge) {
  boot();
  configure(1, canopen::kModeProfileVelocity);
  startAll();
  enable(1, 20000);
  step(300);
  ASSERT_GT(drives_.commandedSpeed(0), 1.0);
  std::size_t mark = log_.size();
  drives_.raiseFault(0, 0x2310);  // current
  step();
  std::vector<Rx> emcy = framesWithId(0x81, mark);
  ASSERT_EQ(emcy.size(), 1u);
  std::uint16_t code = 0;
  std::uint8_t reg = 0;
  ASSERT_TRUE(canopen::parseEmcy(emcy[0].f, code, reg));
  EXPECT_EQ(code, 0x2310);
  EXPECT_EQ(reg, 0x03);  // generic + current
  EXPECT_EQ(drives_.powerState(0), PowerState::kFaultReactionActive);
  EXPECT_NEAR(drives_.commandedSpeed(0) * kUnits, 20000 - kQuickDecel * 1e-3, 1e-6);
  step(60);
  EXPECT_EQ(drives_.powerState(0), PowerState::kFault);
  EXPECT_EQ(drives_.commandedSpeed(0), 0.0);
  EXPECT_EQ(wheels_.speeds()[0], 0.0);
  EXPECT_EQ(readValue(1, od::kErrorCode), 0x2310u);
  EXPECT_EQ(readValue(1, od::kErrorRegister), 0x03u);
  rpdo(1, cw::kEnableOperation, 20000);  // nothing leaves fault
  EXPECT_EQ(drives_.powerState(0), PowerState::kFault);
  mark = log_.size();
  rpdo(1, cw::kDisableVoltage);
  rpdo(1, cw::kFaultReset);
  EXPECT_EQ(drives_.powerState(0), PowerState::kSwitchOnDisabled);
  emcy = framesWithId(0x81, mark);
  ASSERT_EQ(emcy.size(), 1u);
  ASSERT_TRUE(canopen::parseEmcy(emcy[0].f, code, reg));
  EXPECT_EQ(code, 0x0000);
  EXPECT_EQ(reg, 0x00);
  EXPECT_EQ(readValue(1, od::kErrorRegister), 0u);
  EXPECT_EQ(readValue(1, od::kErrorCode), 0u);
  EXPECT_EQ(drives_.counters(0).emcy_sent, 2u);
}

TEST_F(Cia402DrivesTest, DroppedAndDelayedTpdos) {
  boot();
  configure(1, canopen::kModeProfileVelocity);
  configure(2, canopen::kModeProfileVelocity);
  startAll();
  drives_.dropTpdos(0, 3);
  std::size_t mark = log_.size();
  step(50);
  const std::size_t sent1 = framesWithId(0x181, mark).size() + framesWithId(0x281, mark).size();
  const std::size_t sent2 = framesWithId(0x182, mark).size() + framesWithId(0x282, mark).size();
  EXPECT_EQ(sent2, 20u);
  EXPECT_EQ(sent1, 17u);
  EXPECT_EQ(drives_.counters(0).tpdos, 17u);

  drives_.delayTpdos(0, 3 * hal::kMillisecond);
  mark = log_.size();
  step(50);
  std::vector<Rx> late = framesWithId(0x181, mark);
  std::vector<Rx> on_time = framesWithId(0x182, mark);
  ASSERT_GE(late.size(), 9u);
  for (std::size_t i = 0; i < late.size(); ++i) {
    EXPECT_EQ(late[i].t - on_time[i].t, 3 * hal::kMillisecond);
  }
  drives_.delayTpdos(0, 0);
  step(10);
  mark = log_.size();
  step(20);
  late = framesWithId(0x181, mark);
  on_time = framesWithId(0x182, mark);
  ASSERT_EQ(late.size(), on_time.size());
  for (std::size_t i = 0; i < late.size(); ++i) EXPECT_EQ(late[i].t, on_time[i].t);
}

TEST_F(Cia402DrivesTest, InjectedSdoAbortsAndAServerThatStopsAnswering) {
  boot();
  drives_.abortSdo(0, od::kModesOfOperation, 0x08000021);
  std::uint32_t v = 0;
  EXPECT_EQ(write(1, od::kModesOfOperation, 0, 3, 1), 0x08000021u);
  EXPECT_EQ(read(1, od::kModesOfOperation, 0, v), 0x08000021u);
  EXPECT_EQ(write(2, od::kModesOfOperation, 0, 3, 1), 0u);   // only that node
  EXPECT_EQ(write(1, od::kProducerHeartbeat, 0, 0, 2), 0u);  // only that index
  drives_.abortSdo(0, od::kModesOfOperation, 0);
  EXPECT_EQ(write(1, od::kModesOfOperation, 0, 3, 1), 0u);

  drives_.stopAnsweringSdoAfter(0, 2);
  EXPECT_EQ(write(1, od::kProfileAcceleration, 0, 111, 4), 0u);
  EXPECT_EQ(write(1, od::kProfileAcceleration, 0, 222, 4), 0u);
  Sdo r;
  r.kind = SdoKind::kDownloadRequest;
  r.index = od::kProfileAcceleration;
  r.value = 333;
  bool answered = true;
  exchange(1, r, &answered);
  EXPECT_FALSE(answered);
  exchange(1, r, &answered);
  EXPECT_FALSE(answered);
  EXPECT_EQ(readValue(2, od::kDeviceType), 0x00020192u);
  drives_.stopAnsweringSdoAfter(0, -1);
  EXPECT_EQ(readValue(1, od::kProfileAcceleration), 222u);  // the unanswered one was not executed
}

// --- allocation ---

TEST_F(Cia402DrivesTest, StepAllocatesNothingInOperation) {
  boot();
  for (std::uint8_t n = 1; n <= 4; ++n) configure(n, canopen::kModeProfileVelocity);
  startAll();
  for (std::uint8_t n = 1; n <= 4; ++n) enable(n, 10000);
  record_ = false;
  int failures = 0;
  std::uint64_t received = 0;
  {
    test::AllocationGuard guard;
    Sdo status_read;
    status_read.kind = SdoKind::kUploadRequest;
    status_read.index = od::kStatusword;
    const auto sent = [&](const can::Frame& f) {
      return master().send(f) == can::SendResult::kOk ? 0 : 1;
    };
    for (int i = 0; i < 5000; ++i) {
      if (i % 5 == 0) {
        for (std::uint8_t n = 1; n <= 4; ++n) {
          failures += sent(canopen::rpdo1(n, cw::kEnableOperation, (i / 500) * 1000));
        }
      }
      if (i % 20 == 0) failures += sent(canopen::heartbeat(kMaster, NmtState::kOperational));
      if (i % 100 == 0) failures += sent(canopen::sdoRequest(1, status_read));
      if (i == 2500) drives_.raiseFault(3, 0x4210);
      drives_.step(now_);
      can::Frame f;
      while (master().receive(f)) ++received;
      now_ += hal::kMillisecond;
    }
    EXPECT_EQ(guard.count(), 0u);
  }
  EXPECT_EQ(failures, 0);
  EXPECT_GT(received, 5000u);
  EXPECT_EQ(drives_.powerState(0), PowerState::kOperationEnabled);
  EXPECT_EQ(drives_.powerState(3), PowerState::kFault);
  EXPECT_EQ(drives_.counters(0).heartbeat_timeouts, 0u);
}

TEST(Cia402Settings, RejectsBadNodeIds) {
  MemoryCanBus bus;
  IdealWheels wheels;
  Cia402Settings s;
  s.nodes = {1, 2, 2, 4};
  EXPECT_THROW({ Cia402Drives d(bus.endpoint(0), wheels, s); }, std::invalid_argument);
  s.nodes = {1, 2, 3, 128};
  EXPECT_THROW({ Cia402Drives d(bus.endpoint(0), wheels, s); }, std::invalid_argument);
  s.nodes = {1, 2, 3, 4};
  s.gear_ratio = 0.0;
  EXPECT_THROW({ Cia402Drives d(bus.endpoint(0), wheels, s); }, std::invalid_argument);
}

}  // namespace
}  // namespace teleloco::sim
