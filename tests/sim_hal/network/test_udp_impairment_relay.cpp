// The UDP impairment relay over real sockets on 127.0.0.1: forwarding, each impairment, the
// counters, determinism, validation. Datagrams go out in small batches and each batch waits
// until the relay has read it, so that no kernel socket buffer ever overflows; timing is only
// ever asserted as a lower bound (the machine is a loaded 2-vCPU VM).
//

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "sim_hal/network/udp_impairment_relay.h"

namespace teleloco::sim {
namespace {

using Bytes = std::vector<std::uint8_t>;
using SteadyClock = std::chrono::steady_clock;  // CLOCK_MONOTONIC, as the relay's

constexpr auto kPatience = std::chrono::seconds(3);  // bound of every wait; normally ~1 ms
constexpr std::uint32_t kBatch = 16;                 // datagrams sent before waiting for the relay

sockaddr_in ipv4(const std::string& address, std::uint16_t port) {
  sockaddr_in out{};
  out.sin_family = AF_INET;
  out.sin_port = htons(port);
  if (::inet_pton(AF_INET, address.c_str(), &out.sin_addr) != 1) {
    throw std::invalid_argument("test: not an IPv4 address: " + address);
  }
  return out;
}

std::string show(const sockaddr_in& a) {
  char text[INET_ADDRSTRLEN] = {};
  ::inet_ntop(AF_INET, &a.sin_addr, text, sizeof text);
  return std::string(text) + ":" + std::to_string(ntohs(a.sin_port));
}

/// Datagram `seq`: the sequence number little-endian in the first 4 bytes, then a pattern.
Bytes datagram(std::uint32_t seq, std::size_t size) {
  Bytes out(std::max<std::size_t>(size, 4));
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = static_cast<std::uint8_t>(seq * 31U + i * 7U);
  for (std::size_t k = 0; k < 4; ++k) out[k] = static_cast<std::uint8_t>(seq >> (8 * k));
  return out;
}

std::uint32_t seqOf(const Bytes& bytes) {
  std::uint32_t seq = 0;
  for (std::size_t k = 0; k < 4 && k < bytes.size(); ++k) seq |= std::uint32_t{bytes[k]} << (8 * k);
  return seq;
}

std::vector<std::uint32_t> seqsOf(const std::vector<Bytes>& got) {
  std::vector<std::uint32_t> out;
  out.reserve(got.size());
  for (const Bytes& b : got) out.push_back(seqOf(b));
  return out;
}

std::vector<std::uint32_t> range(std::uint32_t first, std::uint32_t end) {
  std::vector<std::uint32_t> out;
  for (std::uint32_t s = first; s < end; ++s) out.push_back(s);
  return out;
}

template <typename Predicate>
bool waitUntil(Predicate done) {
  const auto deadline = SteadyClock::now() + kPatience;
  while (!done()) {
    if (SteadyClock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  return true;
}

/// A test's UDP endpoint on a loopback address, 127.0.0.1 unless told (ephemeral port,
/// non-blocking).
class Endpoint {
 public:
  explicit Endpoint(const std::string& address = "127.0.0.1")
      : fd_(::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0)) {
    if (fd_ < 0) throw std::runtime_error("test endpoint: socket() failed");
    const int buffer = 4 << 20;
    (void)::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &buffer, sizeof buffer);
    sockaddr_in local = ipv4(address, 0);
    socklen_t size = sizeof local;
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0 ||
        ::getsockname(fd_, reinterpret_cast<sockaddr*>(&local), &size) != 0) {
      ::close(fd_);
      throw std::runtime_error("test endpoint: bind() failed");
    }
    port_ = ntohs(local.sin_port);
  }
  ~Endpoint() { ::close(fd_); }
  Endpoint(const Endpoint&) = delete;
  Endpoint& operator=(const Endpoint&) = delete;

  std::uint16_t port() const { return port_; }

  void send(std::uint16_t port, const Bytes& bytes) const { sendTo("127.0.0.1", port, bytes); }

  void sendTo(const std::string& address, std::uint16_t port, const Bytes& bytes) const {
    const sockaddr_in to = ipv4(address, port);
    const ssize_t sent = ::sendto(fd_, bytes.data(), bytes.size(), 0,
                                  reinterpret_cast<const sockaddr*>(&to), sizeof to);
    EXPECT_EQ(sent, static_cast<ssize_t>(bytes.size())) << "sendto() to " << show(to);
  }

  /// Waits (at most kPatience) for one datagram; its bytes and where it came from.
  std::optional<std::pair<Bytes, std::string>> receiveFrom() const {
    pollfd p{fd_, POLLIN, 0};
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(kPatience).count();
    if (::poll(&p, 1, static_cast<int>(ms)) != 1) return std::nullopt;
    std::array<std::uint8_t, 2048> buffer{};
    sockaddr_in from{};
    socklen_t size = sizeof from;
    const ssize_t n =
        ::recvfrom(fd_, buffer.data(), buffer.size(), 0, reinterpret_cast<sockaddr*>(&from), &size);
    if (n < 0) return std::nullopt;
    return std::pair{Bytes(buffer.begin(), buffer.begin() + n), show(from)};
  }

  /// Appends every datagram waiting now.
  void drainInto(std::vector<Bytes>& got) const {
    std::array<std::uint8_t, 2048> buffer{};
    for (int i = 0; i < 100000; ++i) {
      const ssize_t n = ::recv(fd_, buffer.data(), buffer.size(), 0);
      if (n < 0) return;
      got.emplace_back(buffer.begin(), buffer.begin() + n);
    }
  }

  /// Waits (at most kPatience) for one datagram.
  std::optional<Bytes> receive() const {
    pollfd p{fd_, POLLIN, 0};
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(kPatience).count();
    if (::poll(&p, 1, static_cast<int>(ms)) != 1) return std::nullopt;
    std::vector<Bytes> got;
    drainInto(got);
    if (got.size() != 1) return std::nullopt;
    return got.front();
  }

 private:
  int fd_;
  std::uint16_t port_ = 0;
};

RelaySettings routed(RelaySettings settings, const Endpoint& a, const Endpoint& b) {
  settings.target_a = a.port();
  settings.target_b = b.port();
  return settings;
}

/// One direction through a relay: from an endpoint into the relay's port, out to a sink.
struct Path {
  UdpImpairmentRelay& relay;
  Direction direction;
  const Endpoint& from;
  std::uint16_t relay_port;
  const Endpoint& to;
};

/// Endpoint A ↔ relay ↔ endpoint B, the relay running.
struct Rig {
  explicit Rig(const RelaySettings& settings) : relay(routed(settings, a, b)) { relay.start(); }
  Path aToB() { return {relay, Direction::kAToB, a, relay.portA(), b}; }
  Path bToA() { return {relay, Direction::kBToA, b, relay.portB(), a}; }

  Endpoint a;
  Endpoint b;
  UdpImpairmentRelay relay;
};

std::size_t smallSize(std::uint32_t /*seq*/) { return 16; }

/// Sends datagrams first … first + count − 1 along `path` in batches of kBatch, waiting after
/// each until the relay has read them, and collects what reaches the sink so far.
template <typename SizeOf>
void pump(const Path& path, std::uint32_t first, std::uint32_t count, std::vector<Bytes>& got,
          SizeOf size_of) {
  const std::uint64_t base = path.relay.counters(path.direction).received;
  for (std::uint32_t sent = 0; sent < count;) {
    const std::uint32_t batch = std::min(kBatch, count - sent);
    for (std::uint32_t k = 0; k < batch; ++k) {
      path.from.send(path.relay_port, datagram(first + sent + k, size_of(first + sent + k)));
    }
    sent += batch;
    const bool read = waitUntil([&] {
      path.to.drainInto(got);
      return path.relay.counters(path.direction).received >= base + sent;
    });
    ASSERT_TRUE(read) << "the relay did not read datagram " << first + sent - 1;
  }
}

void pump(const Path& path, std::uint32_t first, std::uint32_t count, std::vector<Bytes>& got) {
  pump(path, first, count, got, smallSize);
}

std::uint64_t accountedFor(const RelayCounters& c) {
  return c.forwarded + c.dropped_random + c.dropped_burst + c.dropped_injected + c.overflow +
         c.send_failed;
}

/// Waits until the relay has read `received` datagrams of the path, holds none of them any more
/// and the sink has every copy it sent; returns the counters then.
RelayCounters settle(const Path& path, std::uint64_t received, std::vector<Bytes>& got) {
  RelayCounters c{};
  const bool done = waitUntil([&] {
    path.to.drainInto(got);
    c = path.relay.counters(path.direction);
    return c.received == received && accountedFor(c) == c.received &&
           got.size() == c.forwarded + c.duplicated;
  });
  EXPECT_TRUE(done) << "not settled: received " << c.received << " of " << received
                    << ", accounted for " << accountedFor(c) << ", sink has " << got.size()
                    << " of " << c.forwarded + c.duplicated;
  return c;
}

TEST(UdpImpairmentRelay, NoImpairmentForwardsEverythingInOrderBothWaysByteIdentical) {
  Endpoint a;
  Endpoint b;
  UdpImpairmentRelay relay(RelaySettings{});
  // The targets only known after construction.
  relay.setTarget(Direction::kAToB, b.port());
  relay.setTarget(Direction::kBToA, a.port());
  relay.start();
  const Path a_to_b{relay, Direction::kAToB, a, relay.portA(), b};
  const Path b_to_a{relay, Direction::kBToA, b, relay.portB(), a};

  constexpr std::uint32_t kCount = 400;
  const auto size_of = [](std::uint32_t seq) -> std::size_t {
    return seq % 9 == 0 ? UdpImpairmentRelay::kMaxDatagram : 4 + (seq * 37U) % 700U;
  };
  std::vector<Bytes> at_b;
  std::vector<Bytes> at_a;
  for (std::uint32_t first = 0; first < kCount; first += kBatch) {  // both ways interleaved
    pump(a_to_b, first, kBatch, at_b, size_of);
    pump(b_to_a, 100000 + first, kBatch, at_a, size_of);
  }
  const RelayCounters ab = settle(a_to_b, kCount, at_b);
  const RelayCounters ba = settle(b_to_a, kCount, at_a);

  ASSERT_EQ(at_b.size(), kCount);
  ASSERT_EQ(at_a.size(), kCount);
  for (std::uint32_t i = 0; i < kCount; ++i) {
    ASSERT_EQ(at_b[i], datagram(i, size_of(i))) << "A→B datagram " << i;
    ASSERT_EQ(at_a[i], datagram(100000 + i, size_of(100000 + i))) << "B→A datagram " << i;
  }
  for (const RelayCounters& c : {ab, ba}) {
    EXPECT_EQ(c.forwarded, kCount);
    EXPECT_EQ(c.dropped_random + c.dropped_burst + c.dropped_injected + c.overflow, 0U);
    EXPECT_EQ(c.duplicated, 0U);
    EXPECT_EQ(c.reordered, 0U);
    EXPECT_EQ(c.send_failed, 0U);
  }
}

TEST(UdpImpairmentRelay, RandomDropRateIsWithinBinomialToleranceAndCountersAddUp) {
  RelaySettings settings;
  settings.a_to_b.drop_probability = 0.2;
  settings.seed = 7;
  Rig rig(settings);
  constexpr std::uint32_t kCount = 2000;
  std::vector<Bytes> got;
  pump(rig.aToB(), 0, kCount, got);
  const RelayCounters c = settle(rig.aToB(), kCount, got);

  // Binomial(2000, 0.2): mean 400, σ = √(2000·0.2·0.8) ≈ 17.9; ±5σ fails for fewer than one seed
  // in a million (the outcome is fixed for a given seed anyway).
  const double sigma = std::sqrt(kCount * 0.2 * 0.8);
  EXPECT_NEAR(static_cast<double>(c.dropped_random), kCount * 0.2, 5.0 * sigma);
  EXPECT_EQ(c.received, kCount);
  EXPECT_EQ(c.forwarded + c.dropped_random, kCount);
  EXPECT_EQ(c.dropped_burst + c.dropped_injected + c.overflow + c.send_failed, 0U);
  EXPECT_EQ(got.size(), c.forwarded);
  const std::vector<std::uint32_t> seqs = seqsOf(got);
  EXPECT_TRUE(std::is_sorted(seqs.begin(), seqs.end()));
  EXPECT_EQ(std::adjacent_find(seqs.begin(), seqs.end()), seqs.end());
  // The other direction is untouched.
  std::vector<Bytes> back;
  pump(rig.bToA(), 0, 100, back);
  EXPECT_EQ(settle(rig.bToA(), 100, back).forwarded, 100U);
}

TEST(UdpImpairmentRelay, BurstsLoseRunsOfExactlyBurstLength) {
  constexpr int kLength = 7;
  RelaySettings settings;
  settings.a_to_b.burst_probability = 0.02;
  settings.a_to_b.burst_length = kLength;
  Rig rig(settings);
  constexpr std::uint32_t kCount = 2000;
  std::vector<Bytes> got;
  pump(rig.aToB(), 0, kCount, got);
  const RelayCounters c = settle(rig.aToB(), kCount, got);

  const std::vector<std::uint32_t> seqs = seqsOf(got);
  ASSERT_TRUE(std::is_sorted(seqs.begin(), seqs.end()));
  // Runs of lost datagrams: a burst may start right after another ends, so a run is a multiple
  // of the burst length; only one cut short by the end of the sequence may be shorter.
  std::vector<std::uint32_t> runs;
  std::uint32_t expected = 0;
  for (const std::uint32_t seq : seqs) {
    if (seq > expected) runs.push_back(seq - expected);
    expected = seq + 1;
  }
  for (const std::uint32_t run : runs) EXPECT_EQ(run % kLength, 0U) << "a run of " << run;
  const std::uint32_t tail = kCount - expected;
  EXPECT_LT(tail, static_cast<std::uint32_t>(kLength) * 10U);
  EXPECT_EQ(std::count(runs.begin(), runs.end(), static_cast<std::uint32_t>(kLength)) > 0, true);
  // About 2000 · 0.02 / (1 + 0.02 · 6) ≈ 36 bursts expected.
  EXPECT_GE(runs.size(), 10U);
  EXPECT_EQ(c.dropped_burst, kCount - seqs.size());
  EXPECT_EQ(c.dropped_random + c.dropped_injected + c.overflow, 0U);
  EXPECT_EQ(c.forwarded + c.dropped_burst, kCount);
}

TEST(UdpImpairmentRelay, DropNextLosesExactlyTheNextCount) {
  Rig rig(RelaySettings{});
  std::vector<Bytes> got;
  pump(rig.aToB(), 0, 10, got);
  rig.relay.dropNext(Direction::kAToB, 25);
  pump(rig.aToB(), 10, 100, got);
  const RelayCounters c = settle(rig.aToB(), 110, got);

  std::vector<std::uint32_t> expected = range(0, 10);
  const std::vector<std::uint32_t> after = range(35, 110);
  expected.insert(expected.end(), after.begin(), after.end());
  EXPECT_EQ(seqsOf(got), expected);
  EXPECT_EQ(c.dropped_injected, 25U);
  EXPECT_EQ(c.forwarded, 85U);
  // Only that direction.
  std::vector<Bytes> back;
  pump(rig.bToA(), 0, 30, back);
  const RelayCounters cb = settle(rig.bToA(), 30, back);
  EXPECT_EQ(cb.forwarded, 30U);
  EXPECT_EQ(cb.dropped_injected, 0U);
}

TEST(UdpImpairmentRelay, DelayHoldsEachDatagramAtLeastTheDelay) {
  RelaySettings settings;
  settings.a_to_b.delay = 20 * hal::kMillisecond;
  Rig rig(settings);
  for (std::uint32_t seq = 0; seq < 5; ++seq) {
    const auto sent = SteadyClock::now();
    rig.a.send(rig.relay.portA(), datagram(seq, 32));
    const std::optional<Bytes> got = rig.b.receive();
    const auto held = SteadyClock::now() - sent;
    ASSERT_TRUE(got.has_value()) << "datagram " << seq << " never arrived";
    EXPECT_EQ(seqOf(*got), seq);
    // A lower bound only: how much later it comes depends on the scheduler.
    EXPECT_GE(held, std::chrono::milliseconds(20)) << "datagram " << seq;
  }
}

TEST(UdpImpairmentRelay, JitterReordersAndCountsEveryReorderedDatagram) {
  RelaySettings settings;
  settings.a_to_b.jitter = 5 * hal::kMillisecond;
  settings.a_to_b.delay = 1 * hal::kMillisecond;
  Rig rig(settings);
  constexpr std::uint32_t kCount = 300;
  std::vector<Bytes> got;
  pump(rig.aToB(), 0, kCount, got);
  const RelayCounters c = settle(rig.aToB(), kCount, got);

  std::vector<std::uint32_t> seqs = seqsOf(got);
  // What the sink sees reordered: datagrams that come after one sent later. One sender and one
  // relay socket on loopback keep arrival and release order, so this is the relay's count.
  std::uint64_t observed = 0;
  std::uint32_t highest = 0;
  for (std::size_t i = 0; i < seqs.size(); ++i) {
    if (i > 0 && seqs[i] < highest) ++observed;
    highest = std::max(highest, seqs[i]);
  }
  EXPECT_GT(c.reordered, 0U);
  EXPECT_EQ(c.reordered, observed);
  EXPECT_EQ(c.forwarded, kCount);
  std::sort(seqs.begin(), seqs.end());
  EXPECT_EQ(seqs, range(0, kCount)) << "every datagram exactly once";
}

TEST(UdpImpairmentRelay, DuplicateProbabilityOneDeliversEachTwice) {
  RelaySettings settings;
  settings.b_to_a.duplicate_probability = 1.0;
  Rig rig(settings);
  constexpr std::uint32_t kCount = 200;
  std::vector<Bytes> got;
  pump(rig.bToA(), 0, kCount, got);
  const RelayCounters c = settle(rig.bToA(), kCount, got);

  std::vector<std::uint32_t> expected;
  for (std::uint32_t s = 0; s < kCount; ++s) expected.insert(expected.end(), {s, s});
  EXPECT_EQ(seqsOf(got), expected);
  EXPECT_EQ(c.forwarded, kCount);
  EXPECT_EQ(c.duplicated, kCount);
}

TEST(UdpImpairmentRelay, SameSeedGivesTheSameDecisionsInTwoRelays) {
  RelaySettings settings;
  settings.a_to_b.drop_probability = 0.1;
  settings.a_to_b.burst_probability = 0.02;
  settings.a_to_b.burst_length = 5;
  settings.a_to_b.duplicate_probability = 0.1;
  settings.seed = 1234;
  const auto run = [](const RelaySettings& s) {
    Rig rig(s);
    std::vector<Bytes> got;
    pump(rig.aToB(), 0, 1000, got);
    const RelayCounters c = settle(rig.aToB(), 1000, got);
    EXPECT_GT(c.dropped_random, 0U);
    EXPECT_GT(c.dropped_burst, 0U);
    EXPECT_GT(c.duplicated, 0U);
    return seqsOf(got);
  };
  const std::vector<std::uint32_t> first = run(settings);
  const std::vector<std::uint32_t> second = run(settings);
  EXPECT_EQ(first, second);
  settings.seed = 1235;
  EXPECT_NE(run(settings), first);
}

TEST(UdpImpairmentRelay, InvalidSettingsThrowNamingTheFieldAndTheValue) {
  struct Case {
    void (*mutate)(RelaySettings&);
    const char* field;
    const char* value;
  };
  const Case cases[] = {
      {[](RelaySettings& s) { s.a_to_b.drop_probability = 1.5; }, "a_to_b.drop_probability", "1.5"},
      {[](RelaySettings& s) { s.a_to_b.drop_probability = -0.1; }, "a_to_b.drop_probability",
       "-0.1"},
      {[](RelaySettings& s) {
         s.b_to_a.drop_probability = std::numeric_limits<double>::quiet_NaN();
       },
       "b_to_a.drop_probability", "nan"},
      {[](RelaySettings& s) { s.b_to_a.burst_probability = 2.0; }, "b_to_a.burst_probability", "2"},
      {[](RelaySettings& s) { s.b_to_a.burst_length = -3; }, "b_to_a.burst_length", "-3"},
      {[](RelaySettings& s) { s.a_to_b.burst_probability = 0.1; }, "a_to_b.burst_length", "got 0"},
      {[](RelaySettings& s) { s.a_to_b.delay = -1; }, "a_to_b.delay", "-1"},
      {[](RelaySettings& s) { s.a_to_b.delay = 61 * hal::kSecond; }, "a_to_b.delay", "61000000000"},
      {[](RelaySettings& s) { s.b_to_a.jitter = -5; }, "b_to_a.jitter", "-5"},
      {[](RelaySettings& s) { s.b_to_a.duplicate_probability = 1.01; },
       "b_to_a.duplicate_probability", "1.01"},
      {[](RelaySettings& s) { s.address = "localhost"; }, "address", "localhost"},
      {[](RelaySettings& s) { s.address = "127.0.0.256"; }, "address", "127.0.0.256"},
  };
  for (const Case& c : cases) {
    RelaySettings settings;
    c.mutate(settings);
    try {
      const UdpImpairmentRelay relay(settings);
      ADD_FAILURE() << "no exception for " << c.field;
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(std::string("RelaySettings.") + c.field), std::string::npos) << what;
      EXPECT_NE(what.find(c.value), std::string::npos) << what;
    }
  }
  UdpImpairmentRelay relay(RelaySettings{});
  EXPECT_THROW(relay.setTarget(Direction::kAToB, relay.portA()), std::invalid_argument);
  EXPECT_THROW(relay.setTarget(Direction::kBToA, relay.portB()), std::invalid_argument);
  EXPECT_THROW(relay.dropNext(Direction::kAToB, -1), std::invalid_argument);
}

TEST(UdpImpairmentRelay, AddressesOutsideLoopbackAndTenSlashEightAreRefused) {
  using Field = std::string RelaySettings::*;
  const std::pair<const char*, Field> fields[] = {{"address", &RelaySettings::address},
                                                  {"address_b", &RelaySettings::address_b},
                                                  {"target_address_b", &RelaySettings::target_address_b}};
  for (const auto& [name, field] : fields) {
    for (const char* address : {"0.0.0.0", "192.168.1.10", "172.16.0.1", "128.0.0.1", "126.255.255.255",
                                "9.255.255.255", "11.0.0.1", "255.255.255.255", "::1", "localhost", ""}) {
      if (*address == '\0' && name != std::string("address")) continue;  // empty: the default
      RelaySettings settings;
      settings.*field = address;
      try {
        const UdpImpairmentRelay relay(settings);
        ADD_FAILURE() << "accepted " << name << " = " << address;
      } catch (const std::invalid_argument& e) {
        const std::string what = e.what();
        EXPECT_EQ(what.find(std::string("RelaySettings.") + name + ":"), 0U) << what;
        EXPECT_NE(what.find(std::string("\"") + address + "\""), std::string::npos) << what;
      }
    }
  }
  // 10.0.0.0/8 passes the rule: a target there needs no interface, a bind does (and fails as a
  // bind, not as a setting, where no interface has the address).
  RelaySettings ten_target;
  ten_target.target_address_b = "10.255.0.1";
  EXPECT_NO_THROW(UdpImpairmentRelay{ten_target});
  RelaySettings ten_bind;
  ten_bind.address_b = "10.255.255.254";
  try {
    const UdpImpairmentRelay relay(ten_bind);
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(dynamic_cast<const std::invalid_argument*>(&e), nullptr) << e.what();
    EXPECT_NE(std::string(e.what()).find("socket B"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("10.255.255.254"), std::string::npos) << e.what();
  }
  RelaySettings other_loopback;
  other_loopback.address = "127.0.0.2";  // the whole of 127.0.0.0/8 is on lo
  const UdpImpairmentRelay relay(other_loopback);
  EXPECT_NE(relay.portA(), 0);
  EXPECT_NE(relay.portB(), 0);
  EXPECT_NE(relay.portA(), relay.portB());
}

TEST(UdpImpairmentRelay, SocketBBindsAddressBAndSendsToTargetAddressB) {
  // A on 127.0.0.1 with its peer; B on 127.0.0.2, its peer on 127.0.0.3 (as a veth address and
  // the peer across it, on loopback).
  const Endpoint a("127.0.0.1");
  const Endpoint b("127.0.0.3");
  RelaySettings settings;
  settings.address_b = "127.0.0.2";
  settings.target_address_b = "127.0.0.3";
  settings.target_a = a.port();
  settings.target_b = b.port();
  UdpImpairmentRelay relay(settings);
  relay.start();
  const std::string relay_a = "127.0.0.1:" + std::to_string(relay.portA());
  const std::string relay_b = "127.0.0.2:" + std::to_string(relay.portB());
  for (std::uint32_t seq = 0; seq < 5; ++seq) {
    a.send(relay.portA(), datagram(seq, 24));
    const auto at_b = b.receiveFrom();
    ASSERT_TRUE(at_b.has_value()) << "A→B datagram " << seq;
    EXPECT_EQ(at_b->first, datagram(seq, 24));
    EXPECT_EQ(at_b->second, relay_b) << "out of socket B, bound to address_b";
    b.sendTo("127.0.0.2", relay.portB(), datagram(100 + seq, 24));
    const auto at_a = a.receiveFrom();
    ASSERT_TRUE(at_a.has_value()) << "B→A datagram " << seq;
    EXPECT_EQ(at_a->first, datagram(100 + seq, 24));
    EXPECT_EQ(at_a->second, relay_a) << "out of socket A, to address:target_a";
  }
  // The counters are published after the send: wait for the last one.
  EXPECT_TRUE(waitUntil([&] {
    return relay.counters(Direction::kAToB).forwarded == 5U && relay.counters(Direction::kBToA).forwarded == 5U;
  }));
}

TEST(UdpImpairmentRelay, TargetAddressBDefaultsToAddressB) {
  const Endpoint a;
  const Endpoint b("127.0.0.2");  // B's peer on B's own address
  RelaySettings settings;
  settings.address_b = "127.0.0.2";
  settings.target_a = a.port();
  settings.target_b = b.port();
  UdpImpairmentRelay relay(settings);
  relay.start();
  a.send(relay.portA(), datagram(7, 16));
  const auto at_b = b.receiveFrom();
  ASSERT_TRUE(at_b.has_value());
  EXPECT_EQ(at_b->first, datagram(7, 16));
  EXPECT_EQ(at_b->second, "127.0.0.2:" + std::to_string(relay.portB()));
}

TEST(UdpImpairmentRelay, BindFailureNamesTheAddressThePortAndTheReason) {
  const Endpoint taken;
  RelaySettings settings;
  settings.port_b = taken.port();
  try {
    const UdpImpairmentRelay relay(settings);
    ADD_FAILURE() << "bound a port in use";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("socket B"), std::string::npos) << what;
    EXPECT_NE(what.find("127.0.0.1:" + std::to_string(taken.port())), std::string::npos) << what;
    EXPECT_NE(what.find(std::system_category().message(EADDRINUSE)), std::string::npos) << what;
  }
}

TEST(UdpImpairmentRelay, OversizeDatagramsAndAFullQueueCountAsOverflow) {
  RelaySettings settings;
  settings.a_to_b.delay = 30 * hal::kSecond;  // nothing leaves while the test runs
  Rig rig(settings);
  std::vector<Bytes> got;
  const auto oversize = [](std::uint32_t) { return UdpImpairmentRelay::kMaxDatagram + 1; };
  pump(rig.aToB(), 0, 1, got, oversize);
  constexpr auto kCapacity = static_cast<std::uint32_t>(UdpImpairmentRelay::kQueueCapacity);
  pump(rig.aToB(), 1, kCapacity + 5, got);
  const RelayCounters c = rig.relay.counters(Direction::kAToB);
  EXPECT_EQ(c.received, kCapacity + 6);
  EXPECT_EQ(c.overflow, 6U);
  EXPECT_EQ(c.forwarded, 0U);
  EXPECT_TRUE(got.empty());
  // The other direction still flows (it shares the queue, so it is full too: overflow).
  std::vector<Bytes> back;
  pump(rig.bToA(), 0, 3, back);
  EXPECT_EQ(settle(rig.bToA(), 3, back).overflow, 3U);
}

TEST(UdpImpairmentRelay, DatagramsWithoutATargetFailUntilTheTargetIsSet) {
  Endpoint a;
  Endpoint b;
  UdpImpairmentRelay relay(RelaySettings{});
  relay.start();
  const Path a_to_b{relay, Direction::kAToB, a, relay.portA(), b};
  std::vector<Bytes> got;
  pump(a_to_b, 0, 3, got);
  EXPECT_EQ(settle(a_to_b, 3, got).send_failed, 3U);
  relay.setTarget(Direction::kAToB, b.port());
  pump(a_to_b, 3, 3, got);
  const RelayCounters c = settle(a_to_b, 6, got);
  EXPECT_EQ(c.forwarded, 3U);
  EXPECT_EQ(seqsOf(got), range(3, 6));
}

TEST(UdpImpairmentRelay, StopIsPromptIdempotentAndTheRelayRestarts) {
  Rig rig(RelaySettings{});
  EXPECT_THROW(rig.relay.start(), std::logic_error);
  const auto before = SteadyClock::now();
  rig.relay.stop();
  // Typically about 1 ms; the bound is loose on purpose (loaded VM).
  EXPECT_LT(SteadyClock::now() - before, std::chrono::milliseconds(500));
  rig.relay.stop();
  rig.relay.start();
  std::vector<Bytes> got;
  pump(rig.aToB(), 0, 5, got);
  EXPECT_EQ(settle(rig.aToB(), 5, got).forwarded, 5U);
}

}  // namespace
}  // namespace teleloco::sim
