#include "hal/linux/udp_link.h"

#include <cerrno>
#include <cmath>
#include <stdexcept>

namespace teleloco::hal {
namespace {

using wire::DropReason;

constexpr int kMaxDrainLimit = 4096;
// activate() discards what was queued while inactive; a socket buffer holds a few hundred.
constexpr int kMaxDiscard = 4096;

}  // namespace

void validate(const UdpLinkSettings& s) {
  (void)net::endpoint(s.local_address, s.local_port);  // throws on a malformed address
  (void)net::endpoint(s.peer_address, s.peer_port);
  if (s.max_drain < 1 || s.max_drain > kMaxDrainLimit) {
    throw std::invalid_argument("link setting max_drain = " + std::to_string(s.max_drain) +
                                " datagrams is outside [1, " + std::to_string(kMaxDrainLimit) + "]");
  }
}

template <class Interface>
UdpLink<Interface>::UdpLink(UdpLinkSettings settings, const Clock& clock)
    : settings_(std::move(settings)), clock_(clock) {
  validate(settings_);
}

template <class Interface>
Status UdpLink<Interface>::configure() {
  if (lifecycle_.state() != DeviceState::kUnconfigured) return fail("configure", "not unconfigured");
  this->clearError();
  try {
    socket_ = net::openUdp(net::endpoint(settings_.local_address, settings_.local_port));
    peer_ = net::endpoint(settings_.peer_address, settings_.peer_port);
  } catch (const std::exception& e) {
    socket_.reset();
    return fail("open the UDP socket", "%s", e.what());
  }
  counters_ = {};
  return lifecycle_.configure();
}

template <class Interface>
Status UdpLink<Interface>::activate() {
  if (lifecycle_.state() != DeviceState::kInactive) return fail("activate", "not configured");
  if (settings_.peer_port == 0) {
    return fail("activate", "no peer port (peer_port is 0 and setPeerPort() was not called)");
  }
  this->clearError();
  for (int i = 0; i < kMaxDiscard; ++i) {
    if (net::receiveDatagram(socket_.get(), receive_buffer_) < 0) break;  // EAGAIN: empty
  }
  have_newest_ = false;
  fresh_ = false;
  arrival_ = 0;
  have_round_trip_ = false;
  round_trip_ = 0.0;
  success_.clear();
  return lifecycle_.activate();
}

template <class Interface>
void UdpLink<Interface>::setPeerPort(std::uint16_t port) {
  settings_.peer_port = port;
  peer_ = net::endpoint(settings_.peer_address, port);  // the address was validated
}

template <class Interface>
bool UdpLink<Interface>::waitReadable(Nanoseconds timeout) const {
  return socket_.valid() && net::waitReadable(socket_.get(), timeout);
}

template <class Interface>
Status UdpLink<Interface>::send(const Out& message) {
  if (!lifecycle_.active()) return Status::kError;
  if (linkwire::check(message) != DropReason::kNone) {
    ++counters_.refused;  // the peer would drop it: the safety stage upstream decides
    return Status::kError;
  }
  linkwire::Message<Out> out{{}, message};
  const Nanoseconds now = clock_.now();
  out.stamps.id = next_id_++;  // a failed send uses its id up: the peer sees the loss as a gap
  out.stamps.sent = now;
  if (have_newest_) {
    out.stamps.echo = newest_.stamps.id;
    out.stamps.echo_sent = newest_.stamps.sent;
    out.stamps.hold = now - arrival_;
  }
  const std::size_t size = linkwire::encode(out, send_buffer_);
  last_sent_id_ = out.stamps.id;
  if (net::sendDatagram(socket_.get(), wire::ConstBytes(send_buffer_).first(size), peer_) != 0) {
    ++counters_.send_errors;
    return Status::kOk;  // a lost datagram: the peer's link quality shows it
  }
  ++counters_.sent;
  return Status::kOk;
}

template <class Interface>
void UdpLink<Interface>::drain(Nanoseconds now) {
  bool accepted = false;
  for (int i = 0; i < settings_.max_drain; ++i) {
    const long n = net::receiveDatagram(socket_.get(), receive_buffer_);
    if (n == -EAGAIN) break;
    if (n < 0) {
      ++counters_.receive_errors;
      break;
    }
    const std::size_t size = static_cast<std::size_t>(n);  // cut to the buffer (net::receiveDatagram)
    linkwire::Message<In> message;
    const DropReason reason = linkwire::decode(wire::ConstBytes(receive_buffer_).first(size), message);
    if (reason != DropReason::kNone) {
      counters_.dropped.count(reason);
      continue;
    }
    if (have_newest_ && !wire::newer(message.stamps.id, newest_.stamps.id)) {
      counters_.dropped.count(DropReason::kStale);  // older, or a duplicate
      continue;
    }
    newest_ = message;
    have_newest_ = true;
    fresh_ = true;
    arrival_ = now;
    ++counters_.received;
    accepted = true;
  }
  if (accepted) sampleRoundTrip(now);
}

template <class Interface>
void UdpLink<Interface>::sampleRoundTrip(Nanoseconds now) {
  const linkwire::Stamps& s = newest_.stamps;
  // Only an echo of one of this end's sends (an id from before a restart of ours is not).
  if (s.echo == 0 || last_sent_id_ == 0 || wire::newer(s.echo, last_sent_id_)) return;
  // The two stamps come off the wire and may be anything: one that overflows the difference is
  // as inconsistent as a negative round trip, and gives no sample (found by fuzzing).
  Nanoseconds since_sent = 0, round_trip = 0;
  if (__builtin_sub_overflow(now, s.echo_sent, &since_sent) ||
      __builtin_sub_overflow(since_sent, s.hold, &round_trip) || round_trip < 0) {
    return;
  }
  const double sample = toSeconds(round_trip);
  if (!have_round_trip_) {
    round_trip_ = sample;  // the first sample initialises the filter
    have_round_trip_ = true;
  } else {
    const double dt = toSeconds(now - last_sample_);
    const double gain = 1.0 - std::exp(-dt / toSeconds(kRoundTripTimeConstant));
    round_trip_ += gain * (sample - round_trip_);
  }
  last_sample_ = now;
  ++counters_.round_trip_samples;
}

template <class Interface>
Status UdpLink<Interface>::receive(In& message) {
  if (!lifecycle_.active()) return Status::kError;
  drain(clock_.now());
  success_.record(fresh_);
  if (!fresh_) return Status::kError;
  fresh_ = false;
  message = newest_.payload;
  return Status::kOk;
}

template <class Interface>
LinkQuality UdpLink<Interface>::quality() const {
  return {round_trip_, static_cast<float>(success_.rate()), counters_.received, counters_.dropped.total()};
}

template class UdpLink<StationLink>;
template class UdpLink<RobotLink>;

}  // namespace teleloco::hal
