#pragma once
/// @file udp_impairment_relay.h
/// A deterministic, seeded UDP impairment relay, in place of netem (which this machine's kernel
/// lacks). It owns two sockets, A and B: what arrives at A goes out of B to
/// target_address_b:target_b, what arrives at B goes out of A to address:target_a, after per-direction
/// loss (random, in bursts, injected), a fixed delay plus uniform jitter (which reorders) and
/// duplication. Every decision is drawn from a seeded per-direction std::mt19937_64 in
/// datagram-arrival order, a fixed number of draws per datagram, so the same seed and the same
/// datagram sequence give the same decisions whatever the timing.
///
/// One relay thread; the pending datagrams sit in a fixed-capacity queue allocated by the
/// constructor, so nothing is allocated while the relay runs. Times are CLOCK_MONOTONIC.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>

#include "hal/linux/socket.h"
#include "hal/time.h"

namespace teleloco::sim {

/// The impairment of one direction.
struct Impairment {
  double drop_probability = 0.0;       ///< independent random loss per datagram, [0, 1]
  double burst_probability = 0.0;      ///< probability that a datagram starts a burst loss, [0, 1]
  int burst_length = 0;                ///< datagrams lost per burst, the starting one included;
                                       ///< ≥ 0, and ≥ 1 when burst_probability > 0
  hal::Nanoseconds delay = 0;          ///< fixed one-way delay [ns], ≥ 0
  hal::Nanoseconds jitter = 0;         ///< extra uniform delay in [0, jitter] [ns], ≥ 0; reorders
                                       ///< datagrams that arrive closer together than that
  double duplicate_probability = 0.0;  ///< a forwarded datagram is sent twice, [0, 1]
};

enum class Direction : std::uint8_t { kAToB, kBToA };

/// Every address must be a dotted IPv4 address in 127.0.0.0/8 (loopback) or 10.0.0.0/8 (the
/// private range of the tests' own network namespaces and veth pairs): a relay never binds or
/// targets anything else, so it cannot reach a real network.
///
/// Side A's peer is on A's own address (B→A datagrams go to address:target_a); side B's is at
/// target_address_b, by default B's own bind address. So one relay may join two networks: A on
/// 127.0.0.1 for a program in its namespace, B on a veth address towards a peer in another
/// namespace (tests/hil/host_netns_run.sh).
struct RelaySettings {
  std::string address = "127.0.0.1";  ///< bind address of socket A (and of B if address_b is
                                      ///< empty); B→A datagrams go to this address
  std::string address_b;              ///< bind address of socket B; empty: address
  std::string target_address_b;       ///< where A→B datagrams go; empty: B's bind address
  std::uint16_t port_a = 0;           ///< 0: ephemeral; the bound port is portA()
  std::uint16_t port_b = 0;           ///< 0: ephemeral; the bound port is portB()
  std::uint16_t target_a = 0;  ///< what arrives at B goes out of A to address:target_a (0: unset)
  std::uint16_t target_b = 0;  ///< what arrives at A goes out of B to target_address_b:target_b
                               ///< (0: unset)
  Impairment a_to_b;
  Impairment b_to_a;
  std::uint64_t seed = 1;
};

/// Per direction, in datagrams. Once nothing is pending,
/// received = forwarded + dropped_random + dropped_burst + dropped_injected + overflow +
/// send_failed.
struct RelayCounters {
  std::uint64_t received = 0;          ///< read from the socket
  std::uint64_t forwarded = 0;         ///< sent on (a duplicate's second copy not included)
  std::uint64_t dropped_random = 0;    ///< lost by drop_probability
  std::uint64_t dropped_burst = 0;     ///< lost in a burst
  std::uint64_t dropped_injected = 0;  ///< lost by dropNext()
  std::uint64_t duplicated = 0;        ///< second copies sent
  std::uint64_t reordered = 0;         ///< sent after a datagram that arrived later
  std::uint64_t overflow = 0;          ///< lost: queue full, or larger than kMaxDatagram
  std::uint64_t send_failed = 0;       ///< lost: target still unset, or sendto() failed
};

class UdpImpairmentRelay {
 public:
  static constexpr std::size_t kQueueCapacity = 4096;  ///< pending datagrams, both directions
  static constexpr std::size_t kMaxDatagram = 1500;    ///< [bytes]; larger ones are overflow
  static constexpr int kMaxDrainPerWake = 64;          ///< datagrams read per socket per wake-up
  static constexpr int kMaxReleasePerWake = 256;       ///< datagrams sent per wake-up
  static constexpr hal::Nanoseconds kPollPeriod = hal::kMillisecond;  ///< longest poll wait
  /// A pass of the relay's loop beginning this long after the one before: the host descheduled it.
  static constexpr hal::Nanoseconds kStallThreshold = 15 * hal::kMillisecond;
  static constexpr hal::Nanoseconds kMaxHold = 60 * hal::kSecond;     ///< delay + jitter bound

  /// Validates the settings (std::invalid_argument naming the field and the bad value; an address
  /// outside 127.0.0.0/8 and 10.0.0.0/8 is one), binds
  /// both sockets (std::runtime_error naming the address, the port and strerror) and allocates
  /// the queue. The relay does not run until start().
  explicit UdpImpairmentRelay(RelaySettings settings);
  /// Stops the thread and closes the sockets; pending datagrams are lost.
  ~UdpImpairmentRelay();
  UdpImpairmentRelay(const UdpImpairmentRelay&) = delete;
  UdpImpairmentRelay& operator=(const UdpImpairmentRelay&) = delete;

  std::uint16_t portA() const { return port_a_; }
  std::uint16_t portB() const { return port_b_; }

  /// Where the datagrams of `direction` go (kAToB: target_b, kBToA: target_a); 0 unsets it.
  /// Thread-safe, takes effect for datagrams sent from then on. Throws std::invalid_argument if
  /// the port is one of the relay's own.
  void setTarget(Direction direction, std::uint16_t port);

  /// Starts the relay thread; std::logic_error if it runs already.
  void start();
  /// Stops the thread (returns within about kPollPeriod); pending datagrams stay queued for the
  /// next start(). Idempotent.
  void stop();

  /// The next `count` datagrams of `direction` to arrive are lost (dropped_injected), on top of
  /// any not yet used. Thread-safe; std::invalid_argument if count < 0.
  void dropNext(Direction direction, int count);

  /// A consistent snapshot of one direction's counters, as of the relay's last wake-up.
  /// Thread-safe.
  RelayCounters counters(Direction direction) const;

  /// Passes of the relay's loop that began over kStallThreshold after the one before: the
  /// datagrams it held were late for a reason outside the impairment. Thread-safe.
  std::uint64_t stalls() const { return stalls_.load(std::memory_order_relaxed); }

 private:
  struct Slot {
    hal::Nanoseconds release = 0;  ///< when it goes out [ns, CLOCK_MONOTONIC]
    std::uint64_t arrival = 0;     ///< arrival order over both directions
    std::uint16_t size = 0;        ///< [bytes]
    Direction direction = Direction::kAToB;
    bool duplicate = false;
  };
  /// What the relay thread alone reads and writes for one direction.
  struct Lane {
    Impairment impairment;
    std::mt19937_64 rng;
    int burst_left = 0;             ///< datagrams still to lose in the current burst
    std::uint64_t latest_sent = 0;  ///< the largest arrival number sent so far, + 1
    RelayCounters counters;
  };

  void run();
  void drain(Direction direction);
  void releaseDue(hal::Nanoseconds now);
  void push(std::size_t slot);
  std::size_t pop();
  bool earlier(std::size_t a, std::size_t b) const;
  void publish();

  Lane& lane(Direction d) { return lanes_[static_cast<std::size_t>(d)]; }
  int inputFd(Direction d) const { return d == Direction::kAToB ? fd_a_.get() : fd_b_.get(); }
  int outputFd(Direction d) const { return d == Direction::kAToB ? fd_b_.get() : fd_a_.get(); }

  /// Per direction, where its datagrams go (kAToB: target_address_b, kBToA: address), network
  /// byte order.
  std::array<std::uint32_t, 2> target_addresses_{};
  net::FileDescriptor fd_a_;
  net::FileDescriptor fd_b_;
  std::uint16_t port_a_ = 0;
  std::uint16_t port_b_ = 0;

  std::array<Lane, 2> lanes_{};
  std::unique_ptr<Slot[]> slots_;
  std::unique_ptr<std::byte[]> payload_;  ///< kQueueCapacity × kMaxDatagram
  std::unique_ptr<std::size_t[]> heap_;   ///< pending slots, earliest release on top
  std::size_t heap_size_ = 0;
  std::unique_ptr<std::size_t[]> free_;  ///< free slots, a stack
  std::size_t free_size_ = 0;
  std::uint64_t arrivals_ = 0;

  std::array<std::atomic<std::uint16_t>, 2> targets_{};  ///< per direction, host byte order
  std::array<std::atomic<std::int64_t>, 2> inject_{};    ///< dropNext() datagrams still to lose
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> stalls_{0};
  std::thread thread_;
  std::mutex start_stop_;

  mutable std::mutex published_mutex_;
  std::array<RelayCounters, 2> published_{};
};

}  // namespace teleloco::sim
