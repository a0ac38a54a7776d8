// CAN over UDP (hal/linux/udp_can_wire, docs/protocols.md §2.6) and the transport that receives
// it (hal/linux/udp_can). Input: datagrams, each a size byte and that many bytes, sent from a
// peer on 127.0.0.1 to a UdpCanTransport and received once. Checks: the decoder's contract
// (checkDecoder); the transport reading each datagram once and accounting for it once — dropped
// under the decoder's reason, an error frame (status), an extended or remote frame (skipped), or
// the decoded data frame returned; a returned frame sent back re-encoding to the same datagram;
// no allocation in receive().
#include "tests/fuzz/fuzz_support.h"

#include "hal/linux/udp_can.h"

namespace {

using namespace teleloco;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  fuzz::UdpPeer peer;
  can::UdpCanSettings settings;
  settings.peer_port = peer.port();
  can::UdpCanTransport transport(settings);
  for (int datagrams = 0; datagrams < 16 && !in.empty(); ++datagrams) {
    const std::span<const std::uint8_t> bytes = in.bytes(in.u8() % 48);
    can::Frame decoded;
    const udpcan::DropReason reason = fuzz::checkDecoder(
        bytes, decoded, [](auto b, auto& f) { return udpcan::decode(b, f); },
        [](const can::Frame& f, auto out) { return udpcan::encode(f, out); });

    const can::UdpCanCounters before = transport.counters();
    const std::uint64_t accounted_before = fuzz::accountedDatagrams(transport);
    peer.send(bytes, net::localPort(transport.fd()));
    fuzz::awaitDatagram(transport.fd());
    can::Frame frame;
    bool returned = false;
    {
      fuzz::NoAllocation guard("UdpCanTransport::receive");
      returned = transport.receive(frame);
    }
    const can::UdpCanCounters& after = transport.counters();
    FUZZ_CHECK(after.datagrams == before.datagrams + 1, "the datagram was read once");
    FUZZ_CHECK(fuzz::accountedDatagrams(transport) == accounted_before + 1, "and accounted for once");
    FUZZ_CHECK(returned == (after.received == before.received + 1), "a frame returned is a frame counted");
    if (reason != udpcan::DropReason::kNone) {
      FUZZ_CHECK(after.dropped[reason] == before.dropped[reason] + 1, "dropped under the decoder's reason");
      continue;
    }
    const bool standard_data = (decoded.id & (can::kErrorFlag | can::kExtendedFlag | can::kRemoteFlag)) == 0;
    FUZZ_CHECK(returned == standard_data, "exactly the standard data frames are returned");
    if (!returned) continue;
    FUZZ_CHECK(frame.id == decoded.id && frame.dlc == decoded.dlc && frame.data == decoded.data,
               "the frame returned is the one decoded");
    FUZZ_CHECK(transport.send(frame) == can::SendResult::kOk, "a received frame can be sent back");
    fuzz::awaitDatagram(peer.fd());
    peer.drain([&](std::span<const std::uint8_t> echoed) {
      FUZZ_CHECK(std::equal(echoed.begin(), echoed.end(), bytes.begin(), bytes.end()),
                 "and goes out as the same datagram");
    });
  }
  return 0;
}
