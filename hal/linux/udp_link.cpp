#include "hal/linux/udp_link.h"

#include <cerrno>
#include <cmath>
#include <stdexcept>

#include "hal/linux/link_key.h"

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
    : settings_(std::move(settings)), clock_(clock), session_(newLinkSession()) {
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
  fresh_ = false;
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
  out.stamps.sender_session = session_;
  out.stamps.id = next_id_++;  // a failed send uses its id up: the peer sees the loss as a gap
  out.stamps.sent = now;
  // The session named (§4.7): the bound one, unless it fell silent while a candidate spoke.
  Heard named{};
  if (have_newest_) named = {bound_, newest_.stamps.id, newest_.stamps.sent, arrival_};
  if (candidate_.session != 0 && (!have_newest_ || now - arrival_ > kBoundSilence)) named = candidate_;
  if (named.session != 0) {
    out.stamps.receiver_session = named.session;
    out.stamps.echo = named.id;
    out.stamps.echo_sent = named.sent;
    out.stamps.hold = now - named.arrival;
  }
  const std::size_t size = linkwire::encode(out, settings_.key, send_buffer_);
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
    sockaddr_in from{};
    const long n = net::receiveDatagram(socket_.get(), receive_buffer_, &from);
    if (n == -EAGAIN) break;
    if (n < 0) {
      ++counters_.receive_errors;
      break;
    }
    if (!net::sameEndpoint(from, peer_)) {
      counters_.dropped.count(DropReason::kForeign);  // judged before a byte of it is read
      continue;
    }
    const std::size_t size = static_cast<std::size_t>(n);  // cut to the buffer (net::receiveDatagram)
    linkwire::Message<In> message;
    DropReason reason = linkwire::decode(wire::ConstBytes(receive_buffer_).first(size), settings_.key, message);
    if (reason == DropReason::kNone) reason = judgeSession(message.stamps, now);
    if (reason != DropReason::kNone) {
      counters_.dropped.count(reason);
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
bool UdpLink<Interface>::retired(std::uint64_t session) const {
  for (const std::uint64_t r : retired_) {
    if (r == session) return true;
  }
  return false;
}

template <class Interface>
DropReason UdpLink<Interface>::judgeSession(const linkwire::Stamps& s, Nanoseconds now) {
  if (retired(s.sender_session)) return DropReason::kBadSession;  // a peer we left: never again
  if (s.sender_session == bound_) {
    if (s.receiver_session != session_) return DropReason::kBadSession;
    // The replay window: only what is newer than the newest accepted (a duplicate is not).
    return have_newest_ && !wire::newer(s.id, newest_.stamps.id) ? DropReason::kStale : DropReason::kNone;
  }
  if (s.receiver_session != 0 && s.receiver_session != session_) return DropReason::kBadSession;
  // The handshake: a new peer session that has lately heard this one, so not a replay.
  Nanoseconds echo_age = 0;
  const bool heard_us_lately = s.receiver_session == session_ && s.echo != 0 && last_sent_id_ != 0 &&
                               !wire::newer(s.echo, last_sent_id_) &&
                               !__builtin_sub_overflow(now, s.echo_sent, &echo_age) && echo_age >= 0 &&
                               echo_age <= kHandshakeWindow;
  if (heard_us_lately) {
    if (bound_ != 0) {
      retired_[next_retired_] = bound_;
      next_retired_ = (next_retired_ + 1) % retired_.size();
    }
    bound_ = s.sender_session;
    have_newest_ = false;
    if (candidate_.session == bound_) candidate_ = {};
    ++counters_.bindings;
    return DropReason::kNone;
  }
  if (candidate_.session != s.sender_session || wire::newer(s.id, candidate_.id)) {
    candidate_ = {s.sender_session, s.id, s.sent, now};
  }
  return DropReason::kUnbound;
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
