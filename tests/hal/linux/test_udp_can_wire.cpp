// CAN over UDP's datagram against docs/protocols.md §2.6: the bytes at the offsets written by hand
// from the document (not from the encoder), the round trip of standard and extended identifiers,
// remote and error frames, DLC 0 and 8, and every drop reason by a crafted datagram, each
// leaving the decoder's output untouched.

#include "hal/linux/udp_can_wire.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace teleloco::udpcan {
namespace {

using Buffer = std::vector<std::uint8_t>;

can::Frame frame(std::uint32_t can_id, std::uint8_t dlc, std::initializer_list<std::uint8_t> data = {}) {
  can::Frame f;
  f.id = can_id;
  f.dlc = dlc;
  std::size_t i = 0;
  for (const std::uint8_t b : data) f.data[i++] = b;
  return f;
}

Buffer encoded(const can::Frame& f) {
  Buffer out(kDatagramSize, 0xA5);  // not zero: every byte must be written
  EXPECT_EQ(encode(f, out), kDatagramSize);
  return out;
}

/// A valid datagram, by hand: standard id 0x181, DLC 6, data 01..06.
Buffer valid() {
  return {0x54, 0x43, 0x01, 0x00, 0x81, 0x01, 0x00, 0x00, 0x06, 0x00, 0x00, 0x00,
          0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x00, 0x00};
}

TEST(UdpCanWire, TheDatagramHasTheDocumentedBytesAtTheDocumentedOffsets) {
  // An SDO request to node 2 (0x602), DLC 8; then a TPDO2 (DLC 4) whose unused bytes hold junk.
  const Buffer sdo = encoded(frame(0x602, 8, {0x2F, 0x60, 0x60, 0x00, 0x03, 0x00, 0x00, 0x80}));
  EXPECT_EQ(sdo, (Buffer{0x54, 0x43,              // 0: magic "TC"
                         0x01,                    // 2: version
                         0x00,                    // 3: reserved
                         0x02, 0x06, 0x00, 0x00,  // 4: can_id 0x602, little-endian
                         0x08,                    // 8: DLC
                         0x00, 0x00, 0x00,        // 9: reserved
                         0x2F, 0x60, 0x60, 0x00, 0x03, 0x00, 0x00, 0x80}));  // 12: data
  const Buffer tpdo = encoded(frame(0x282, 4, {0xDD, 0xCC, 0xBB, 0xAA, 0xEE, 0xEE, 0xEE, 0xEE}));
  EXPECT_EQ(Buffer(tpdo.begin() + 12, tpdo.end()), (Buffer{0xDD, 0xCC, 0xBB, 0xAA, 0, 0, 0, 0}))
      << "bytes past the DLC go out as zero";
  EXPECT_EQ(tpdo[8], 4);
  // The flag bits are SocketCAN's, in the same u32: EFF is bit 31, RTR bit 30.
  const Buffer extended = encoded(frame(can::kExtendedFlag | 0x1ABCDEF, 0));
  EXPECT_EQ(Buffer(extended.begin() + 4, extended.begin() + 8), (Buffer{0xEF, 0xCD, 0xAB, 0x81}));
  const Buffer remote = encoded(frame(can::kRemoteFlag | 0x701, 1, {0x05}));
  EXPECT_EQ(Buffer(remote.begin() + 4, remote.begin() + 9), (Buffer{0x01, 0x07, 0x00, 0x40, 0x01}));
  EXPECT_EQ(Buffer(remote.begin() + 12, remote.end()), Buffer(8, 0)) << "a remote frame carries no data";
  EXPECT_EQ(kDatagramSize, 20u);
}

TEST(UdpCanWire, StandardExtendedRemoteAndErrorFramesRoundTrip) {
  const std::vector<can::Frame> frames = {
      frame(0x000, 0),                                                      // NMT id, DLC 0
      frame(0x080, 0),                                                      // SYNC
      frame(0x7FF, 8, {1, 2, 3, 4, 5, 6, 7, 8}),                            // highest standard id, DLC 8
      frame(0x181, 6, {0x27, 0x06, 0x10, 0x27, 0x00, 0x00}),                // a TPDO1
      frame(can::kExtendedFlag | 0x00000000, 0),                            // extended id 0
      frame(can::kExtendedFlag | 0x1FFFFFFF, 8, {9, 8, 7, 6, 5, 4, 3, 2}),  // highest extended id
      frame(can::kRemoteFlag | 0x701, 1),                                   // remote, standard
      frame(can::kRemoteFlag | can::kExtendedFlag | 0x18DAF110, 8),         // remote, extended, DLC 8
      frame(can::kErrorFlag | 0x040, 8, {0, 0x10, 0, 0, 0, 0, 0, 0}),       // error frame (bus-off)
  };
  for (const can::Frame& f : frames) {
    const Buffer bytes = encoded(f);
    can::Frame back;
    back.data.fill(0x5A);
    ASSERT_EQ(decode(bytes, back), DropReason::kNone) << std::hex << f.id;
    EXPECT_EQ(back.id, f.id);
    EXPECT_EQ(back.dlc, f.dlc) << std::hex << f.id;
    EXPECT_EQ(back.data, f.data) << std::hex << f.id;
  }
}

TEST(UdpCanWire, OnlyClassicFramesAreEncodable) {
  EXPECT_TRUE(encodable(frame(0x7FF, 8)));
  EXPECT_FALSE(encodable(frame(0x800, 0))) << "a standard id has 11 bits";
  EXPECT_TRUE(encodable(frame(can::kExtendedFlag | 0x800, 0)));
  EXPECT_FALSE(encodable(frame(0x123, 9))) << "classic CAN: DLC 0–8";
}

struct Crafted {
  const char* what;
  Buffer bytes;
  DropReason reason;
};

Buffer with(Buffer b, std::size_t at, std::uint8_t value) {
  b[at] = value;
  return b;
}

TEST(UdpCanWire, EveryMalformedDatagramIsDroppedForItsReason) {
  Buffer longer = valid();
  longer.push_back(0);
  Buffer shorter = valid();
  shorter.pop_back();
  Buffer remote_with_data = with(valid(), 7, 0x40);  // RTR, DLC 6, data 01..06
  const std::vector<Crafted> cases = {
      {"empty", {}, DropReason::kShort},
      {"19 bytes", shorter, DropReason::kShort},
      {"21 bytes", longer, DropReason::kLong},
      {"the arm protocol's magic \"TL\"", with(valid(), 1, 0x4C), DropReason::kBadMagic},
      {"magic byte order swapped", with(with(valid(), 0, 0x43), 1, 0x54), DropReason::kBadMagic},
      {"version 0", with(valid(), 2, 0), DropReason::kBadVersion},
      {"version 2", with(valid(), 2, 2), DropReason::kBadVersion},
      {"DLC 9", with(valid(), 8, 9), DropReason::kBadDlc},
      {"DLC 15 (CAN FD's)", with(valid(), 8, 15), DropReason::kBadDlc},
      {"standard id 0x800", with(valid(), 5, 0x08), DropReason::kBadId},
      {"standard id with bit 28", with(valid(), 7, 0x10), DropReason::kBadId},
      {"byte 3", with(valid(), 3, 1), DropReason::kReservedNotZero},
      {"byte 9", with(valid(), 9, 1), DropReason::kReservedNotZero},
      {"byte 10", with(valid(), 10, 0x80), DropReason::kReservedNotZero},
      {"byte 11 (len8_dlc)", with(valid(), 11, 9), DropReason::kReservedNotZero},
      {"data byte 6 past DLC 6", with(valid(), 18, 1), DropReason::kReservedNotZero},
      {"data byte 7 past DLC 6", with(valid(), 19, 0xFF), DropReason::kReservedNotZero},
      {"a remote frame with data", remote_with_data, DropReason::kReservedNotZero},
      {"bad magic before bad version", with(with(valid(), 0, 0), 2, 7), DropReason::kBadMagic},
  };
  for (const Crafted& c : cases) {
    can::Frame out = frame(0x555, 2, {0xAB, 0xCD});
    const can::Frame before = out;
    EXPECT_EQ(decode(c.bytes, out), c.reason) << c.what;
    EXPECT_EQ(out.id, before.id) << c.what << ": the output is untouched";
    EXPECT_EQ(out.dlc, before.dlc) << c.what;
    EXPECT_EQ(out.data, before.data) << c.what;
  }
  can::Frame out;
  EXPECT_EQ(decode(valid(), out), DropReason::kNone);
  EXPECT_EQ(out.id, 0x181u);
  EXPECT_EQ(out.dlc, 6);
  // An extended id may use bits 11–28; an error frame's class too.
  EXPECT_EQ(decode(with(with(valid(), 5, 0x08), 7, 0x80), out), DropReason::kNone);
  EXPECT_EQ(out.id, can::kExtendedFlag | 0x881u);
  EXPECT_EQ(decode(with(with(valid(), 5, 0x08), 7, 0x20), out), DropReason::kNone);
}

TEST(UdpCanWire, DropReasonsHaveNamesAndCount) {
  EXPECT_STREQ(toString(DropReason::kReservedNotZero), "reserved not zero");
  EXPECT_STREQ(toString(DropReason::kBadDlc), "bad DLC");
  DropCounters counters;
  counters.count(DropReason::kShort);
  counters.count(DropReason::kBadId);
  counters.count(DropReason::kBadId);
  EXPECT_EQ(counters[DropReason::kBadId], 2u);
  EXPECT_EQ(counters.total(), 3u);
}

}  // namespace
}  // namespace teleloco::udpcan
