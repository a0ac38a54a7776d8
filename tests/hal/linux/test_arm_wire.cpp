// The arm protocol's encoders and decoders against docs/protocols.md §1: byte offsets written by
// hand from the document (not from the encoder), every drop reason, and that a dropped message
// leaves the decoder's output untouched.

#include "hal/linux/arm_wire.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace teleloco::armwire {
namespace {

using Buffer = std::vector<std::uint8_t>;

StateMessage sampleState() {
  StateMessage m;
  m.id = 0x0102030405060708ull;
  m.stamp = -5;
  for (std::size_t i = 0; i < 7; ++i) {
    m.q[i] = 0.1 * double(i + 1);
    m.dq[i] = -0.2 * double(i);
    m.tau_measured[i] = 1.5 * double(i);
    m.tau_applied[i] = -3.25 * double(i);
  }
  m.errors = kErrorTorqueLimit;
  m.mode = ArmMode::kTorque;
  m.success_rate = 0.97f;
  return m;
}

Buffer encoded(const StateMessage& m) {
  Buffer b(kStateSize);
  EXPECT_EQ(encode(m, b), kStateSize);
  return b;
}

/// Rewrites the checksum so that a test reaches the check after it.
void reseal(Buffer& b) { wire::putU32(b, b.size() - 4, wire::crc32(wire::ConstBytes(b).first(b.size() - 4))); }

TEST(ArmWire, CrcIsTheIeeeOne) {
  const char* text = "123456789";
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(text);
  EXPECT_EQ(wire::crc32(wire::ConstBytes(bytes, 9)), 0xCBF43926u);
}

TEST(ArmWire, StateBytesSitWhereTheDocumentSays) {
  const Buffer b = encoded(sampleState());
  EXPECT_EQ(b[0], 0x54);  // "TL"
  EXPECT_EQ(b[1], 0x4C);
  EXPECT_EQ(b[2], 1);     // version
  EXPECT_EQ(b[3], 0x01);  // kind State
  EXPECT_EQ(b[4] | (b[5] << 8), 259);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(b[std::size_t(6 + i)], 8 - i) << "id byte " << i;  // little-endian
  EXPECT_EQ(b[14], 0xFB);  // stamp −5, two's complement
  double q1 = 0.0;
  const std::uint64_t bits = wire::getU64(b, 22);
  std::memcpy(&q1, &bits, 8);
  EXPECT_EQ(q1, 0.1);
  EXPECT_EQ(wire::getF64(b, 22 + 56 * 3 + 8 * 6), -3.25 * 6);  // tau_applied[6]
  EXPECT_EQ(wire::getU32(b, 246), kErrorTorqueLimit);
  EXPECT_EQ(b[250], 1);  // mode torque
  EXPECT_EQ(wire::getF32(b, 251), 0.97f);
  EXPECT_EQ(wire::getU32(b, 255), wire::crc32(wire::ConstBytes(b).first(255)));
}

TEST(ArmWire, EveryKindRoundTrips) {
  StateMessage state;
  ASSERT_EQ(decode(encoded(sampleState()), state), DropReason::kNone);
  EXPECT_EQ(state.id, sampleState().id);
  EXPECT_EQ(state.stamp, -5);
  EXPECT_EQ(state.q, sampleState().q);
  EXPECT_EQ(state.tau_applied, sampleState().tau_applied);
  EXPECT_EQ(state.mode, ArmMode::kTorque);
  EXPECT_EQ(state.success_rate, 0.97f);

  Buffer b(kMaxMessageSize);
  CommandMessage command{42, {1, -2, 3, -4, 5, -6, 7}, kFlagFinished}, command_out;
  ASSERT_EQ(encode(command, b), kCommandSize);
  EXPECT_EQ(b[3], 0x02);
  EXPECT_EQ(wire::getU64(b, 6), 42u);
  EXPECT_EQ(wire::getF64(b, 14 + 8 * 6), 7.0);
  EXPECT_EQ(b[70], kFlagFinished);
  ASSERT_EQ(decode(wire::ConstBytes(b).first(kCommandSize), command_out), DropReason::kNone);
  EXPECT_EQ(command_out.echo, 42u);
  EXPECT_EQ(command_out.tau, command.tau);
  EXPECT_EQ(command_out.flags, kFlagFinished);

  ConnectMessage connect{kVersion, 50123}, connect_out;
  ASSERT_EQ(encode(connect, b), kConnectSize);
  EXPECT_EQ(wire::getU16(b, 6), 50123);
  ASSERT_EQ(decode(wire::ConstBytes(b).first(kConnectSize), connect_out), DropReason::kNone);
  EXPECT_EQ(connect_out.udp_port, 50123);

  ConnectReplyMessage reply{ConnectStatus::kAccepted, kVersion, 4242}, reply_out;
  ASSERT_EQ(encode(reply, b), kConnectReplySize);
  EXPECT_EQ(b[6], 0);
  EXPECT_EQ(wire::getU16(b, 9), 4242);
  ASSERT_EQ(decode(wire::ConstBytes(b).first(kConnectReplySize), reply_out), DropReason::kNone);
  EXPECT_EQ(reply_out.udp_port, 4242);

  RequestMessage request{7, RequestKind::kResetReflex}, request_out;
  ASSERT_EQ(encode(request, b), kRequestSize);
  EXPECT_EQ(b[10], 3);
  ASSERT_EQ(decode(wire::ConstBytes(b).first(kRequestSize), request_out), DropReason::kNone);
  EXPECT_EQ(request_out.id, 7u);
  EXPECT_EQ(request_out.request, RequestKind::kResetReflex);

  ReplyMessage answer{7, ReplyStatus::kRefused}, answer_out;
  ASSERT_EQ(encode(answer, b), kReplySize);
  ASSERT_EQ(decode(wire::ConstBytes(b).first(kReplySize), answer_out), DropReason::kNone);
  EXPECT_EQ(answer_out.status, ReplyStatus::kRefused);
}

/// Each malformation, its reason; the output keeps its sentinel.
TEST(ArmWire, EveryMalformedStateIsDroppedForItsReason) {
  struct Case {
    const char* name;
    DropReason reason;
    void (*spoil)(Buffer&);
  };
  const Case cases[] = {
      {"empty", DropReason::kShort, [](Buffer& b) { b.clear(); }},
      {"header only", DropReason::kShort, [](Buffer& b) { b.resize(6); }},
      {"truncated", DropReason::kShort, [](Buffer& b) { b.resize(200); }},
      {"one byte long", DropReason::kLong, [](Buffer& b) { b.push_back(0); }},
      {"magic", DropReason::kBadMagic, [](Buffer& b) { b[0] = 0x55; reseal(b); }},
      {"version", DropReason::kBadVersion, [](Buffer& b) { b[2] = 2; reseal(b); }},
      {"kind", DropReason::kBadKind, [](Buffer& b) { b[3] = 0x02; reseal(b); }},
      {"length field", DropReason::kBadLength, [](Buffer& b) { b[4] = 0x04; reseal(b); }},
      {"checksum", DropReason::kBadChecksum, [](Buffer& b) { b[30] ^= 0x01; }},
      {"NaN q", DropReason::kNonFinite,
       [](Buffer& b) { wire::putF64(b, 22, std::numeric_limits<double>::quiet_NaN()); reseal(b); }},
      {"inf torque", DropReason::kNonFinite,
       [](Buffer& b) { wire::putF64(b, 134 + 8, std::numeric_limits<double>::infinity()); reseal(b); }},
      {"NaN rate", DropReason::kNonFinite,
       [](Buffer& b) { wire::putF32(b, 251, std::numeric_limits<float>::quiet_NaN()); reseal(b); }},
      {"mode 3", DropReason::kBadValue, [](Buffer& b) { b[250] = 3; reseal(b); }},
      {"unknown error bit", DropReason::kBadValue, [](Buffer& b) { wire::putU32(b, 246, 1u << 9); reseal(b); }},
      {"rate above 1", DropReason::kBadValue, [](Buffer& b) { wire::putF32(b, 251, 1.5f); reseal(b); }},
  };
  for (const Case& c : cases) {
    Buffer b = encoded(sampleState());
    c.spoil(b);
    StateMessage out;
    out.id = 99;
    EXPECT_EQ(decode(b, out), c.reason) << c.name;
    EXPECT_EQ(out.id, 99u) << c.name << ": the output was touched";
  }
}

TEST(ArmWire, MalformedCommandsAreDropped) {
  Buffer b(kCommandSize);
  (void)encode(CommandMessage{5, {}, 0}, b);
  CommandMessage out;
  b[70] = 0x80;  // unknown flag
  reseal(b);
  EXPECT_EQ(decode(b, out), DropReason::kBadValue);
  (void)encode(CommandMessage{5, {}, 0}, b);
  wire::putF64(b, 14, -std::numeric_limits<double>::infinity());
  reseal(b);
  EXPECT_EQ(decode(b, out), DropReason::kNonFinite);
  (void)encode(CommandMessage{5, {}, 0}, b);
  EXPECT_EQ(decode(wire::ConstBytes(b).first(74), out), DropReason::kShort);
  Buffer state = encoded(sampleState());
  EXPECT_EQ(decode(state, out), DropReason::kBadKind) << "a state is no command";
}

TEST(ArmWire, ConnectAcceptsAnyVersionSoTheArmCanAnswerIt) {
  Buffer b(kConnectSize);
  (void)encode(ConnectMessage{9, 1000}, b);
  ConnectMessage out;
  ASSERT_EQ(decode(b, out), DropReason::kNone);
  EXPECT_EQ(out.version, 9);
  (void)encode(ConnectMessage{kVersion, 0}, b);
  EXPECT_EQ(decode(b, out), DropReason::kBadValue) << "port 0";
}

TEST(ArmWire, NewerFollowsSerialNumberOrderAcrossWrapAround) {
  EXPECT_TRUE(newer(2, 1));
  EXPECT_FALSE(newer(1, 1));
  EXPECT_FALSE(newer(1, 2));
  const std::uint64_t max = std::numeric_limits<std::uint64_t>::max();
  EXPECT_TRUE(newer(0, max));
  EXPECT_TRUE(newer(3, max - 3));
  EXPECT_FALSE(newer(max - 3, 3));
}

TEST(ArmWire, DropCountersTotalLeavesOutNone) {
  DropCounters c;
  c.count(DropReason::kShort);
  c.count(DropReason::kShort);
  c.count(DropReason::kStale);
  EXPECT_EQ(c[DropReason::kShort], 2u);
  EXPECT_EQ(c.total(), 3u);
}

}  // namespace
}  // namespace teleloco::armwire
