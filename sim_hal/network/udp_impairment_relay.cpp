#include "sim_hal/network/udp_impairment_relay.h"

#include "hal/linux/realtime_clock.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <ctime>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <utility>

namespace teleloco::sim {
namespace {

using hal::Nanoseconds;
using hal::monotonicNow;

// Kernel buffers asked for on both sockets (best effort, capped by net.core.[rw]mem_max): a
// 1 kHz stream plus test bursts must not overflow them while the relay thread is descheduled.
constexpr int kSocketBuffer = 4 << 20;

[[noreturn]] void fail(const std::string& field, const std::string& why) {
  throw std::invalid_argument("RelaySettings." + field + ": " + why);
}

template <typename T>
std::string show(T value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

void checkProbability(const std::string& field, double p) {
  if (!(p >= 0.0 && p <= 1.0)) fail(field, "must be in [0, 1] (got " + show(p) + ")");
}

void checkHold(const std::string& field, Nanoseconds t) {
  if (t < 0 || t > UdpImpairmentRelay::kMaxHold) {
    fail(field,
         "must be in [0, " + show(UdpImpairmentRelay::kMaxHold) + "] ns (got " + show(t) + " ns)");
  }
}

void checkImpairment(const std::string& name, const Impairment& i) {
  checkProbability(name + ".drop_probability", i.drop_probability);
  checkProbability(name + ".burst_probability", i.burst_probability);
  if (i.burst_length < 0) {
    fail(name + ".burst_length", "must be >= 0 (got " + show(i.burst_length) + ")");
  }
  if (i.burst_probability > 0.0 && i.burst_length == 0) {
    fail(name + ".burst_length",
         "must be >= 1 when burst_probability > 0 (got 0, burst_probability " +
             show(i.burst_probability) + ")");
  }
  checkHold(name + ".delay", i.delay);
  checkHold(name + ".jitter", i.jitter);
  if (i.delay + i.jitter > UdpImpairmentRelay::kMaxHold) {
    fail(name + ".jitter", "delay + jitter must be at most " + show(UdpImpairmentRelay::kMaxHold) +
                               " ns (got " + show(i.delay) + " + " + show(i.jitter) + " ns)");
  }
  checkProbability(name + ".duplicate_probability", i.duplicate_probability);
}

/// The address in network byte order; only 127.0.0.0/8 (loopback) and 10.0.0.0/8 (the tests'
/// own namespaces and veth pairs), so the relay can never reach a real network.
std::uint32_t parseAllowed(const std::string& field, const std::string& address) {
  in_addr parsed{};
  if (::inet_pton(AF_INET, address.c_str(), &parsed) != 1) {
    fail(field, "must be a dotted IPv4 address in 127.0.0.0/8 or 10.0.0.0/8 (got \"" + address + "\")");
  }
  const std::uint32_t first = ntohl(parsed.s_addr) >> 24;
  if (first != 127U && first != 10U) {
    fail(field, "must be in 127.0.0.0/8 (loopback) or 10.0.0.0/8 (test namespaces) only (got \"" + address +
                    "\")");
  }
  return parsed.s_addr;
}

sockaddr_in socketAddress(std::uint32_t address, std::uint16_t port) {
  sockaddr_in out{};
  out.sin_family = AF_INET;
  out.sin_port = htons(port);
  out.sin_addr.s_addr = address;
  return out;
}

/// A bound non-blocking UDP socket with large buffers; throws std::runtime_error naming the
/// socket, address:port and why.
net::FileDescriptor openSocket(const std::string& address, std::uint16_t port, const char* name) {
  try {
    net::FileDescriptor fd = net::openUdp(net::endpoint(address, port));
    const int buffer = kSocketBuffer;
    // Best effort: a smaller buffer still works, only with less slack.
    (void)::setsockopt(fd.get(), SOL_SOCKET, SO_RCVBUF, &buffer, sizeof buffer);
    (void)::setsockopt(fd.get(), SOL_SOCKET, SO_SNDBUF, &buffer, sizeof buffer);
    return fd;
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("UdpImpairmentRelay: socket ") + name + ": " + e.what());
  }
}

std::uint64_t splitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/// Uniform in [0, 1) from the top 53 bits: the same on every platform, unlike
/// std::uniform_real_distribution, whose algorithm the standard leaves open.
double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

constexpr std::size_t index(Direction d) { return static_cast<std::size_t>(d); }

}  // namespace

UdpImpairmentRelay::UdpImpairmentRelay(RelaySettings settings) {
  const std::uint32_t address_a = parseAllowed("address", settings.address);
  if (settings.address_b.empty()) {
    settings.address_b = settings.address;
  } else {
    (void)parseAllowed("address_b", settings.address_b);
  }
  const std::uint32_t target_address_b =
      settings.target_address_b.empty() ? parseAllowed("address_b", settings.address_b)
                                        : parseAllowed("target_address_b", settings.target_address_b);
  target_addresses_[index(Direction::kAToB)] = target_address_b;
  target_addresses_[index(Direction::kBToA)] = address_a;
  checkImpairment("a_to_b", settings.a_to_b);
  checkImpairment("b_to_a", settings.b_to_a);

  slots_ = std::make_unique<Slot[]>(kQueueCapacity);
  // One more buffer than slots: where a datagram is read when the queue is full.
  payload_ = std::make_unique<std::byte[]>((kQueueCapacity + 1) * kMaxDatagram);
  heap_ = std::make_unique<std::size_t[]>(kQueueCapacity);
  free_ = std::make_unique<std::size_t[]>(kQueueCapacity);
  for (std::size_t i = 0; i < kQueueCapacity; ++i) free_[i] = kQueueCapacity - 1 - i;
  free_size_ = kQueueCapacity;

  for (const Direction d : {Direction::kAToB, Direction::kBToA}) {
    Lane& l = lane(d);
    l.impairment = d == Direction::kAToB ? settings.a_to_b : settings.b_to_a;
    l.rng.seed(splitMix64(settings.seed ^ splitMix64(index(d) + 1)));
  }

  fd_a_ = openSocket(settings.address, settings.port_a, "A");
  fd_b_ = openSocket(settings.address_b, settings.port_b, "B");
  port_a_ = net::localPort(fd_a_.get());
  port_b_ = net::localPort(fd_b_.get());
  for (const auto& [field, port] :
       {std::pair{"target_a", settings.target_a}, std::pair{"target_b", settings.target_b}}) {
    if (port != 0 && (port == port_a_ || port == port_b_)) {
      fail(field, "is one of the relay's own ports (" + show(port_a_) + ", " + show(port_b_) +
                      "), which would loop (got " + show(port) + ")");
    }
  }
  targets_[index(Direction::kAToB)].store(settings.target_b);
  targets_[index(Direction::kBToA)].store(settings.target_a);
}

UdpImpairmentRelay::~UdpImpairmentRelay() { stop(); }

void UdpImpairmentRelay::setTarget(Direction direction, std::uint16_t port) {
  if (port != 0 && (port == port_a_ || port == port_b_)) {
    throw std::invalid_argument("UdpImpairmentRelay::setTarget: port " + show(port) +
                                " is one of the relay's own ports, which would loop");
  }
  targets_[index(direction)].store(port);
}

void UdpImpairmentRelay::start() {
  const std::lock_guard lock(start_stop_);
  if (thread_.joinable()) throw std::logic_error("UdpImpairmentRelay::start: already running");
  running_.store(true);
  thread_ = std::thread([this] { run(); });
}

void UdpImpairmentRelay::stop() {
  const std::lock_guard lock(start_stop_);
  running_.store(false);
  if (thread_.joinable()) thread_.join();
}

void UdpImpairmentRelay::dropNext(Direction direction, int count) {
  if (count < 0) {
    throw std::invalid_argument("UdpImpairmentRelay::dropNext: count must be >= 0 (got " +
                                show(count) + ")");
  }
  inject_[index(direction)].fetch_add(count);
}

RelayCounters UdpImpairmentRelay::counters(Direction direction) const {
  const std::lock_guard lock(published_mutex_);
  return published_[index(direction)];
}

void UdpImpairmentRelay::run() {
  (void)::pthread_setname_np(::pthread_self(), "udp_relay");
  pollfd fds[2] = {{fd_a_.get(), POLLIN, 0}, {fd_b_.get(), POLLIN, 0}};
  Nanoseconds last_pass = monotonicNow();
  while (running_.load()) {
    const Nanoseconds pass = monotonicNow();
    if (pass - last_pass > kStallThreshold) stalls_.fetch_add(1, std::memory_order_relaxed);
    last_pass = pass;
    releaseDue(pass);
    Nanoseconds wait = kPollPeriod;
    if (heap_size_ > 0) {
      wait = std::clamp(slots_[heap_[0]].release - monotonicNow(), Nanoseconds{0}, kPollPeriod);
    }
    const timespec timeout{0, static_cast<long>(wait)};
    if (::ppoll(fds, 2, &timeout, nullptr) > 0) {
      // POLLERR too: reading is what clears a pending socket error.
      if ((fds[0].revents & (POLLIN | POLLERR)) != 0) drain(Direction::kAToB);
      if ((fds[1].revents & (POLLIN | POLLERR)) != 0) drain(Direction::kBToA);
    }
    publish();
  }
}

void UdpImpairmentRelay::drain(Direction direction) {
  Lane& l = lane(direction);
  const Impairment& imp = l.impairment;
  std::atomic<std::int64_t>& inject = inject_[index(direction)];
  for (int i = 0; i < kMaxDrainPerWake; ++i) {
    const bool room = free_size_ > 0;
    const std::size_t slot = room ? free_[free_size_ - 1] : kQueueCapacity;
    std::byte* buffer = payload_.get() + slot * kMaxDatagram;
    // MSG_TRUNC: the datagram's real size, so an oversize one is seen as such.
    const ssize_t size = ::recv(inputFd(direction), buffer, kMaxDatagram, MSG_TRUNC);
    if (size < 0) {
      if (errno == EINTR) continue;
      break;  // EAGAIN: drained; anything else: try again at the next wake-up
    }
    const Nanoseconds now = monotonicNow();
    ++l.counters.received;
    const std::uint64_t arrival = arrivals_++;

    // Four draws per datagram whatever becomes of it, so that datagram k's decisions depend on
    // the seed and k only (not on injected losses, a full queue or the timing).
    const double u_drop = uniform(l.rng);
    const double u_burst = uniform(l.rng);
    const double u_duplicate = uniform(l.rng);
    const double u_jitter = uniform(l.rng);
    bool in_burst = false;
    if (l.burst_left > 0) {
      --l.burst_left;
      in_burst = true;
    } else if (u_burst < imp.burst_probability) {  // validated: burst_length >= 1 here
      l.burst_left = imp.burst_length - 1;
      in_burst = true;
    }

    if (inject.load() > 0) {
      inject.fetch_sub(1);  // only this thread decrements, so the count cannot go below 0
      ++l.counters.dropped_injected;
    } else if (static_cast<std::size_t>(size) > kMaxDatagram || !room) {
      ++l.counters.overflow;
    } else if (in_burst) {
      ++l.counters.dropped_burst;
    } else if (u_drop < imp.drop_probability) {
      ++l.counters.dropped_random;
    } else {
      Nanoseconds extra = 0;
      if (imp.jitter > 0) {
        extra = std::min(imp.jitter,
                         static_cast<Nanoseconds>(u_jitter * static_cast<double>(imp.jitter + 1)));
      }
      Slot& s = slots_[slot];
      s.release = now + imp.delay + extra;
      s.arrival = arrival;
      s.size = static_cast<std::uint16_t>(size);
      s.direction = direction;
      s.duplicate = u_duplicate < imp.duplicate_probability;
      --free_size_;
      push(slot);
    }
  }
}

void UdpImpairmentRelay::releaseDue(Nanoseconds now) {
  for (int i = 0; i < kMaxReleasePerWake && heap_size_ > 0; ++i) {
    const std::size_t slot = heap_[0];
    const Slot& s = slots_[slot];
    if (s.release > now) break;
    pop();
    Lane& l = lane(s.direction);
    const std::uint16_t port = targets_[index(s.direction)].load();
    const sockaddr_in to = socketAddress(target_addresses_[index(s.direction)], port);
    const std::byte* data = payload_.get() + slot * kMaxDatagram;
    const auto send = [&] {
      return ::sendto(outputFd(s.direction), data, s.size, 0,
                      reinterpret_cast<const sockaddr*>(&to),
                      sizeof to) == static_cast<ssize_t>(s.size);
    };
    if (port == 0 || !send()) {
      ++l.counters.send_failed;
    } else {
      ++l.counters.forwarded;
      if (s.arrival + 1 < l.latest_sent) {
        ++l.counters.reordered;
      } else {
        l.latest_sent = s.arrival + 1;
      }
      if (s.duplicate && send()) ++l.counters.duplicated;
    }
    free_[free_size_++] = slot;
  }
}

bool UdpImpairmentRelay::earlier(std::size_t a, std::size_t b) const {
  const Slot& x = slots_[a];
  const Slot& y = slots_[b];
  return x.release < y.release || (x.release == y.release && x.arrival < y.arrival);
}

void UdpImpairmentRelay::push(std::size_t slot) {
  std::size_t i = heap_size_++;
  heap_[i] = slot;
  while (i > 0) {
    const std::size_t parent = (i - 1) / 2;
    if (!earlier(heap_[i], heap_[parent])) break;
    std::swap(heap_[i], heap_[parent]);
    i = parent;
  }
}

std::size_t UdpImpairmentRelay::pop() {
  const std::size_t top = heap_[0];
  heap_[0] = heap_[--heap_size_];
  std::size_t i = 0;
  for (;;) {
    const std::size_t left = 2 * i + 1;
    if (left >= heap_size_) break;
    const std::size_t right = left + 1;
    const std::size_t child =
        right < heap_size_ && earlier(heap_[right], heap_[left]) ? right : left;
    if (!earlier(heap_[child], heap_[i])) break;
    std::swap(heap_[i], heap_[child]);
    i = child;
  }
  return top;
}

void UdpImpairmentRelay::publish() {
  const std::lock_guard lock(published_mutex_);
  published_[0] = lanes_[0].counters;
  published_[1] = lanes_[1].counters;
}

}  // namespace teleloco::sim
