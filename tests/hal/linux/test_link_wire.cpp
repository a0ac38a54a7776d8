// The link's encoders and decoders against docs/protocols.md §4.1–4.3 and §4.7: byte offsets
// written by hand from the document (not from the encoder), the tag computed here from the
// document's definition with libsodium directly (not through the codec), every drop reason, and
// that a dropped message leaves the decoder's output untouched.

#include "hal/linux/link_wire.h"

#include <gtest/gtest.h>
#include <sodium.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <vector>

namespace teleloco::linkwire {
namespace {

using Buffer = std::vector<std::uint8_t>;
using wire::DropReason;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

Stamps sampleStamps() {
  return {0x1112131415161718ull, 0x2122232425262728ull, 0x0102030405060708ull, -5, 41, 1'000'000'007, 250'000};
}

Key sampleKey() {
  Key key;
  for (std::size_t i = 0; i < key.bytes.size(); ++i) key.bytes[i] = static_cast<std::uint8_t>(3 * i + 1);
  return key;
}

CommandMessage sampleCommand() {
  CommandMessage m;
  m.stamps = sampleStamps();
  hal::LinkCommand& p = m.payload;
  p.control_mode = 1;
  p.motion_mode = 1;
  p.interface = hal::LinkInterface::kArm;
  p.flags = hal::kLinkFlagEngage;
  p.epoch = 0xA1B2C3D4u;
  p.offset_position = {0.1, -0.2, 0.3};
  p.offset_quaternion = {0.5, -0.5, 0.5, -0.5};
  p.twist = {1.0, 2.0, 3.0, -4.0, -5.0, -6.0};
  p.base_twist = {0.25, -0.5, 0.75};
  p.station_state = hal::LinkState::kAwaitingEngage;
  return m;
}

StatusMessage sampleStatus() {
  StatusMessage m;
  m.stamps = sampleStamps();
  hal::LinkStatus& p = m.payload;
  p.tip_position = {0.4, 0.0, 0.6};
  p.tip_quaternion = {0.0, 1.0, 0.0, 0.0};
  p.control_mode = 1;
  p.motion_mode = 0;
  p.epoch = 77;
  p.faults = 0xDEADBEEFu;  // any bits: the robot supervisor's
  p.hqp_status = 250;      // any value
  p.robot_state = hal::LinkState::kLost;
  p.base_twist = {-0.1, 0.2, -0.3};
  return m;
}

template <class M>
Buffer encoded(const M& m, std::size_t size) {
  Buffer b(size);
  EXPECT_EQ(encode(m, sampleKey(), b), size);
  return b;
}
Buffer encoded(const CommandMessage& m) { return encoded(m, kCommandSize); }
Buffer encoded(const StatusMessage& m) { return encoded(m, kStatusSize); }

/// The tag of §4.7 as the document defines it: XChaCha20-Poly1305 (IETF) of an empty message, the
/// bytes before the tag as associated data, the nonce sender session ‖ id ‖ kind ‖ 7 zeros.
std::array<std::uint8_t, 16> documentedTag(const Buffer& b, const Key& key) {
  std::array<std::uint8_t, 24> nonce{};
  for (std::size_t i = 0; i < 8; ++i) nonce[i] = b[6 + i];    // sender session
  for (std::size_t i = 0; i < 8; ++i) nonce[8 + i] = b[22 + i];  // id
  nonce[16] = b[3];                                               // kind
  std::array<std::uint8_t, 16> tag{};
  unsigned long long size = 0;
  std::uint8_t none = 0;
  EXPECT_EQ(sodium_init() >= 0, true);
  crypto_aead_xchacha20poly1305_ietf_encrypt_detached(&none, tag.data(), &size, &none, 0, b.data(), b.size() - 20,
                                                      nullptr, nonce.data(), key.bytes.data());
  return tag;
}

/// Rewrites the checksum so that a test reaches the check after it (the tag is checked after
/// the frame: a change the frame's checks catch needs no tag).
void recrc(Buffer& b) { wire::putU32(b, b.size() - 4, wire::crc32(wire::ConstBytes(b).first(b.size() - 4))); }
/// Rewrites the tag and the checksum: a genuine message with what a test changed.
void reseal(Buffer& b) {
  const std::array<std::uint8_t, 16> tag = documentedTag(b, sampleKey());
  std::copy(tag.begin(), tag.end(), b.end() - 20);
  recrc(b);
}

void expectHeader(const Buffer& b, std::uint8_t kind, std::size_t length) {
  ASSERT_EQ(b.size(), length);
  EXPECT_EQ(b[0], 0x54);  // "TL"
  EXPECT_EQ(b[1], 0x4C);
  EXPECT_EQ(b[2], 2);     // version
  EXPECT_EQ(b[3], kind);
  EXPECT_EQ(b[4], static_cast<std::uint8_t>(length & 0xFF));
  EXPECT_EQ(b[5], static_cast<std::uint8_t>(length >> 8));
  EXPECT_EQ(wire::getU64(b, 6), 0x1112131415161718ull);  // sender session
  EXPECT_EQ(b[6], 0x18);                                  // little-endian
  EXPECT_EQ(wire::getU64(b, 14), 0x2122232425262728ull);  // receiver session
  for (int i = 0; i < 8; ++i) EXPECT_EQ(b[std::size_t(22 + i)], 8 - i) << "id byte " << i;  // little-endian
  EXPECT_EQ(b[30], 0xFB);  // sent −5, two's complement
  EXPECT_EQ(b[37], 0xFF);
  EXPECT_EQ(wire::getU64(b, 38), 41u);
  EXPECT_EQ(wire::getI64(b, 46), 1'000'000'007);
  EXPECT_EQ(wire::getI64(b, 54), 250'000);
  const std::array<std::uint8_t, 16> tag = documentedTag(b, sampleKey());
  EXPECT_TRUE(std::equal(tag.begin(), tag.end(), b.begin() + std::ptrdiff_t(length - 20))) << "the tag at length − 20";
  EXPECT_EQ(wire::getU32(b, length - 4), wire::crc32(wire::ConstBytes(b).first(length - 4)));
}

TEST(LinkWire, CommandBytesSitWhereTheDocumentSays) {
  const Buffer b = encoded(sampleCommand());
  expectHeader(b, 0x20, 219);
  EXPECT_EQ(b[62], 1);  // control mode
  EXPECT_EQ(b[63], 1);  // motion mode
  EXPECT_EQ(b[64], 1);  // interface: leader arm
  EXPECT_EQ(b[65], 1);  // flags: engage
  EXPECT_EQ(b[66], 0xD4);  // epoch, little-endian
  EXPECT_EQ(b[69], 0xA1);
  EXPECT_EQ(wire::getU64(b, 70), std::bit_cast<std::uint64_t>(0.1));  // offset position
  EXPECT_EQ(wire::getF64(b, 86), 0.3);
  EXPECT_EQ(wire::getF64(b, 94), 0.5);  // offset quaternion w … z
  EXPECT_EQ(wire::getF64(b, 118), -0.5);
  EXPECT_EQ(wire::getF64(b, 126), 1.0);  // twist v, ω
  EXPECT_EQ(wire::getF64(b, 166), -6.0);
  EXPECT_EQ(wire::getF64(b, 174), 0.25);  // base twist
  EXPECT_EQ(wire::getF64(b, 190), 0.75);
  EXPECT_EQ(b[198], 3);  // station link state: awaiting re-engage
}

TEST(LinkWire, StatusBytesSitWhereTheDocumentSays) {
  const Buffer b = encoded(sampleStatus());
  expectHeader(b, 0x21, 174);
  EXPECT_EQ(wire::getF64(b, 62), 0.4);  // tip position
  EXPECT_EQ(wire::getF64(b, 78), 0.6);
  EXPECT_EQ(wire::getF64(b, 94), 1.0);  // tip quaternion x
  EXPECT_EQ(wire::getF64(b, 110), 0.0);
  EXPECT_EQ(b[118], 1);  // control mode
  EXPECT_EQ(b[119], 0);  // motion mode
  EXPECT_EQ(wire::getU32(b, 120), 77u);
  EXPECT_EQ(b[124], 0xEF);  // faults, little-endian
  EXPECT_EQ(b[127], 0xDE);
  EXPECT_EQ(b[128], 250);  // HQP status
  EXPECT_EQ(b[129], 2);    // robot link state: lost
  EXPECT_EQ(wire::getF64(b, 130), -0.1);  // base twist
  EXPECT_EQ(wire::getF64(b, 146), -0.3);
}

void expectStamps(const Stamps& a, const Stamps& b) {
  EXPECT_EQ(a.sender_session, b.sender_session);
  EXPECT_EQ(a.receiver_session, b.receiver_session);
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.sent, b.sent);
  EXPECT_EQ(a.echo, b.echo);
  EXPECT_EQ(a.echo_sent, b.echo_sent);
  EXPECT_EQ(a.hold, b.hold);
}

TEST(LinkWire, BothKindsRoundTrip) {
  const CommandMessage command = sampleCommand();
  CommandMessage command_out;
  ASSERT_EQ(decode(encoded(command), sampleKey(), command_out), DropReason::kNone);
  expectStamps(command_out.stamps, command.stamps);
  const hal::LinkCommand& c = command_out.payload;
  EXPECT_EQ(c.control_mode, 1);
  EXPECT_EQ(c.motion_mode, 1);
  EXPECT_EQ(c.interface, hal::LinkInterface::kArm);
  EXPECT_EQ(c.flags, hal::kLinkFlagEngage);
  EXPECT_EQ(c.epoch, command.payload.epoch);
  EXPECT_EQ(c.offset_position, command.payload.offset_position);
  EXPECT_EQ(c.offset_quaternion, command.payload.offset_quaternion);
  EXPECT_EQ(c.twist, command.payload.twist);
  EXPECT_EQ(c.base_twist, command.payload.base_twist);
  EXPECT_EQ(c.station_state, hal::LinkState::kAwaitingEngage);

  const StatusMessage status = sampleStatus();
  StatusMessage status_out;
  ASSERT_EQ(decode(encoded(status), sampleKey(), status_out), DropReason::kNone);
  expectStamps(status_out.stamps, status.stamps);
  const hal::LinkStatus& s = status_out.payload;
  EXPECT_EQ(s.tip_position, status.payload.tip_position);
  EXPECT_EQ(s.tip_quaternion, status.payload.tip_quaternion);
  EXPECT_EQ(s.control_mode, 1);
  EXPECT_EQ(s.motion_mode, 0);
  EXPECT_EQ(s.epoch, 77u);
  EXPECT_EQ(s.faults, 0xDEADBEEFu);
  EXPECT_EQ(s.hqp_status, 250);
  EXPECT_EQ(s.robot_state, hal::LinkState::kLost);
  EXPECT_EQ(s.base_twist, status.payload.base_twist);

  // The default payloads (identity quaternions, all zero) are valid messages too, in a session.
  CommandMessage default_command;
  default_command.stamps.sender_session = 1;
  ASSERT_EQ(decode(encoded(default_command), sampleKey(), command_out), DropReason::kNone);
  StatusMessage default_status;
  default_status.stamps.sender_session = 1;
  ASSERT_EQ(decode(encoded(default_status), sampleKey(), status_out), DropReason::kNone);
}

struct Case {
  const char* name;
  DropReason reason;
  void (*spoil)(Buffer&);
};

/// Each malformation, its reason; the output keeps its sentinel.
template <class M>
void expectDropped(const M& sample, const std::vector<Case>& cases) {
  for (const Case& c : cases) {
    Buffer b = encoded(sample);
    c.spoil(b);
    M out;
    out.stamps.id = 99;
    out.payload.epoch = 99;
    EXPECT_EQ(decode(b, sampleKey(), out), c.reason) << c.name;
    EXPECT_EQ(out.stamps.id, 99u) << c.name << ": the output was touched";
    EXPECT_EQ(out.payload.epoch, 99u) << c.name << ": the output was touched";
  }
}

/// The framing's reasons, the same for both kinds.
std::vector<Case> framingCases() {
  return {
      {"empty", DropReason::kShort, [](Buffer& b) { b.clear(); }},
      {"header only", DropReason::kShort, [](Buffer& b) { b.resize(6); }},
      {"one byte short", DropReason::kShort, [](Buffer& b) { b.pop_back(); }},
      {"one byte long", DropReason::kLong, [](Buffer& b) { b.push_back(0); }},
      {"magic", DropReason::kBadMagic, [](Buffer& b) { b[1] = 0x4D; reseal(b); }},
      {"version 1 (no key)", DropReason::kBadVersion, [](Buffer& b) { b[2] = 1; reseal(b); }},
      {"version 3", DropReason::kBadVersion, [](Buffer& b) { b[2] = 3; reseal(b); }},
      {"an arm kind", DropReason::kBadKind, [](Buffer& b) { b[3] = 0x01; reseal(b); }},
      {"length field", DropReason::kBadLength,
       [](Buffer& b) { b[4] = static_cast<std::uint8_t>(b[4] + 1); reseal(b); }},
      {"checksum", DropReason::kBadChecksum, [](Buffer& b) { b[60] ^= 0x10; }},
      {"checksum field", DropReason::kBadChecksum, [](Buffer& b) { b.back() ^= 0x01; }},
      // The tag: any byte it covers changed, or the tag itself, with the CRC made good again.
      {"the sender session (the nonce)", DropReason::kBadTag, [](Buffer& b) { b[7] ^= 0x01; recrc(b); }},
      {"a payload byte", DropReason::kBadTag, [](Buffer& b) { b[70] ^= 0x80; recrc(b); }},
      {"the receiver session", DropReason::kBadTag, [](Buffer& b) { b[14] ^= 0x01; recrc(b); }},
      {"the id (the nonce)", DropReason::kBadTag, [](Buffer& b) { b[22] ^= 0x01; recrc(b); }},
      {"the tag", DropReason::kBadTag, [](Buffer& b) { b[b.size() - 20] ^= 0x01; recrc(b); }},
      {"an all-zero tag", DropReason::kBadTag,
       [](Buffer& b) { std::fill(b.end() - 20, b.end() - 4, std::uint8_t{0}); recrc(b); }},
      {"sender session 0, genuine", DropReason::kBadValue,
       [](Buffer& b) { for (std::size_t i = 6; i < 14; ++i) b[i] = 0; reseal(b); }},
  };
}

TEST(LinkWire, EveryMalformedCommandIsDroppedForItsReason) {
  expectDropped(sampleCommand(), framingCases());
  expectDropped(sampleCommand(), {
      {"a Status's kind", DropReason::kBadKind, [](Buffer& b) { b[3] = 0x21; reseal(b); }},
      {"NaN offset position", DropReason::kNonFinite, [](Buffer& b) { wire::putF64(b, 78, kNaN); reseal(b); }},
      {"inf offset quaternion", DropReason::kNonFinite, [](Buffer& b) { wire::putF64(b, 102, kInf); reseal(b); }},
      {"NaN twist", DropReason::kNonFinite, [](Buffer& b) { wire::putF64(b, 166, kNaN); reseal(b); }},
      {"-inf base twist", DropReason::kNonFinite, [](Buffer& b) { wire::putF64(b, 190, -kInf); reseal(b); }},
      {"control mode 2", DropReason::kBadValue, [](Buffer& b) { b[62] = 2; reseal(b); }},
      {"motion mode 2", DropReason::kBadValue, [](Buffer& b) { b[63] = 2; reseal(b); }},
      {"interface 2", DropReason::kBadValue, [](Buffer& b) { b[64] = 2; reseal(b); }},
      {"unknown flag bit", DropReason::kBadValue, [](Buffer& b) { b[65] |= 0x02; reseal(b); }},
      {"flag bit 7", DropReason::kBadValue, [](Buffer& b) { b[65] = 0x80; reseal(b); }},
      {"link state 4", DropReason::kBadValue, [](Buffer& b) { b[198] = 4; reseal(b); }},
      {"quaternion norm 1 + 2e-6", DropReason::kBadValue,
       [](Buffer& b) {
         for (std::size_t i = 0; i < 4; ++i) wire::putF64(b, 94 + 8 * i, 0.5 * (1 + 2e-6));
         reseal(b);
       }},
      {"zero quaternion", DropReason::kBadValue,
       [](Buffer& b) { for (std::size_t i = 0; i < 4; ++i) wire::putF64(b, 94 + 8 * i, 0.0); reseal(b); }},
  });
}

TEST(LinkWire, EveryMalformedStatusIsDroppedForItsReason) {
  expectDropped(sampleStatus(), framingCases());
  expectDropped(sampleStatus(), {
      {"a Command's kind", DropReason::kBadKind, [](Buffer& b) { b[3] = 0x20; reseal(b); }},
      {"NaN tip position", DropReason::kNonFinite, [](Buffer& b) { wire::putF64(b, 70, kNaN); reseal(b); }},
      {"inf tip quaternion", DropReason::kNonFinite, [](Buffer& b) { wire::putF64(b, 86, kInf); reseal(b); }},
      {"NaN base twist", DropReason::kNonFinite, [](Buffer& b) { wire::putF64(b, 146, kNaN); reseal(b); }},
      {"control mode 2", DropReason::kBadValue, [](Buffer& b) { b[118] = 2; reseal(b); }},
      {"motion mode 255", DropReason::kBadValue, [](Buffer& b) { b[119] = 255; reseal(b); }},
      {"link state 4", DropReason::kBadValue, [](Buffer& b) { b[129] = 4; reseal(b); }},
      {"quaternion norm 1 − 2e-6", DropReason::kBadValue,
       [](Buffer& b) { wire::putF64(b, 94, 1 - 2e-6); reseal(b); }},
  });
}

TEST(LinkWire, QuaternionNormWithinTheToleranceIsAccepted) {
  CommandMessage command = sampleCommand();
  for (double& v : command.payload.offset_quaternion) v *= 1 + 0.5e-6;
  CommandMessage out;
  EXPECT_EQ(decode(encoded(command), sampleKey(), out), DropReason::kNone);
  StatusMessage status = sampleStatus();
  status.payload.tip_quaternion[1] = 1 - 0.5e-6;
  StatusMessage status_out;
  EXPECT_EQ(decode(encoded(status), sampleKey(), status_out), DropReason::kNone);
}

TEST(LinkWire, CheckNamesWhatTheDecoderWouldDrop) {
  EXPECT_EQ(check(sampleCommand().payload), DropReason::kNone);
  EXPECT_EQ(check(sampleStatus().payload), DropReason::kNone);
  hal::LinkCommand command = sampleCommand().payload;
  command.twist[2] = kNaN;
  EXPECT_EQ(check(command), DropReason::kNonFinite);
  command = sampleCommand().payload;
  command.interface = static_cast<hal::LinkInterface>(7);
  EXPECT_EQ(check(command), DropReason::kBadValue);
  hal::LinkStatus status = sampleStatus().payload;
  status.robot_state = static_cast<hal::LinkState>(hal::kLinkStateCount);
  EXPECT_EQ(check(status), DropReason::kBadValue);
}

}  // namespace
}  // namespace teleloco::linkwire
