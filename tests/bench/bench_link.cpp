// The link's datagram cost (docs/protocols.md §4.7): one Command encoded, tagged, verified and
// decoded — what a station's send and a robot's receive add up to per tick — beside the tag's
// two libsodium calls alone, so that the plain codec's share (framing, CRC, values) is the
// difference, printed. Issue 22's goal: at most 2 us per datagram for the whole.

#include <sodium.h>

#include <array>

#include "hal/linux/link_wire.h"
#include "tests/bench/latency_stats.h"
#include "tests/support/link_peer.h"

namespace teleloco::bench {
namespace {

linkwire::CommandMessage sampleCommand() {
  linkwire::CommandMessage m;
  m.stamps = {0x1234'5678'9ABC'DEF0ull, 0x0FED'CBA9'8765'4321ull, 1, 1'000'000, 7, 900'000, 100'000};
  m.payload.control_mode = 1;
  m.payload.interface = hal::LinkInterface::kArm;
  m.payload.flags = hal::kLinkFlagEngage;
  m.payload.epoch = 3;
  m.payload.offset_position = {0.01, -0.02, 0.03};
  m.payload.twist = {0.1, 0.0, 0.0, 0.0, 0.0, 0.2};
  m.payload.base_twist = {0.2, 0.0, 0.1};
  return m;
}

void authenticatedDatagram(benchmark::State& state) {
  const linkwire::Key key = test::testLinkKey();
  linkwire::CommandMessage m = sampleCommand();
  std::array<std::uint8_t, linkwire::kCommandSize> bytes{};
  linkwire::CommandMessage out;
  timeEachCall(state, "link datagram: encode+tag+verify+decode", [&] {
    ++m.stamps.id;
    const std::size_t n = linkwire::encode(m, key, bytes);
    const wire::DropReason r = linkwire::decode(wire::ConstBytes(bytes).first(n), key, out);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(out);
  });
  if (out.stamps.id != m.stamps.id) state.SkipWithError("the datagram did not decode");
}

// The tag's two calls alone, as link_wire makes them: XChaCha20-Poly1305 over an empty message
// with the datagram before the tag as associated data.
void tagAndVerify(benchmark::State& state) {
  if (sodium_init() < 0) state.SkipWithError("libsodium could not be initialised");
  const linkwire::Key key = test::testLinkKey();
  std::array<std::uint8_t, linkwire::kCommandSize> bytes{};
  (void)linkwire::encode(sampleCommand(), key, bytes);
  std::array<std::uint8_t, 24> nonce{};
  std::array<std::uint8_t, 16> tag{};
  const std::size_t covered = linkwire::kCommandSize - 20;
  std::uint8_t none = 0;
  int verified = 0;
  timeEachCall(state, "link tag: sign+verify (libsodium)", [&] {
    ++nonce[8];
    unsigned long long size = 0;
    crypto_aead_xchacha20poly1305_ietf_encrypt_detached(&none, tag.data(), &size, &none, 0, bytes.data(), covered,
                                                        nullptr, nonce.data(), key.bytes.data());
    verified += crypto_aead_xchacha20poly1305_ietf_decrypt_detached(&none, nullptr, &none, 0, tag.data(), bytes.data(),
                                                                    covered, nonce.data(), key.bytes.data()) == 0;
    benchmark::DoNotOptimize(verified);
  });
}

BENCHMARK(authenticatedDatagram)->Iterations(200000)->Unit(benchmark::kMicrosecond);
BENCHMARK(tagAndVerify)->Iterations(200000)->Unit(benchmark::kMicrosecond);

void printTargets() {
  printLatencyTarget("link datagram: encode+tag+verify+decode", "median", &LatencySummary::median_ns, 2.0);
  printLatencyTarget("link datagram: encode+tag+verify+decode", "p99", &LatencySummary::p99_ns, 2.0);
  const LatencySummary* whole = summaryOf("link datagram: encode+tag+verify+decode");
  const LatencySummary* tag = summaryOf("link tag: sign+verify (libsodium)");
  if (whole != nullptr && tag != nullptr) {
    std::printf("the plain codec (framing, CRC, values): %.3f us of the median, the tag %.3f us (%.0f %%)\n",
                (whole->median_ns - tag->median_ns) / 1e3, tag->median_ns / 1e3,
                100.0 * tag->median_ns / whole->median_ns);
  }
}

}  // namespace
}  // namespace teleloco::bench

int main(int argc, char** argv) {
  const int status = teleloco::bench::runBenchmarks(argc, argv);
  teleloco::bench::printTargets();
  return status;
}
