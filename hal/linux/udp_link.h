#pragma once
/// @file udp_link.h
/// The UDP transport of the leader–follower link (docs/protocols.md §4): one class for both ends,
/// UdpStationLink (sends Commands, receives Statuses) and UdpRobotLink (the reverse). configure()
/// binds the socket; send()/receive() are the per-tick path — they never block, never allocate
/// and never throw. receive() drains the socket (at most max_drain datagrams), keeps the newest
/// message by id in serial-number order, drops and counts every malformed, stale or duplicate one
/// by reason, and measures the link: the round trip from the echoes (§4.5), smoothed, and the
/// fraction of receive() calls that found a fresh message. The graded loss policy (§4.4) is the
/// composition's, on its own clock.

#include <array>
#include <cstdint>
#include <string>

#include "hal/clock.h"
#include "hal/device.h"
#include "hal/link.h"
#include "hal/linux/link_wire.h"
#include "hal/linux/socket.h"
#include "hal/linux/success_window.h"

namespace teleloco::hal {

struct UdpLinkSettings {
  std::string name = "link";              ///< for messages ("station link", "robot link")
  std::string local_address = "0.0.0.0";  ///< where this end's socket binds (IPv4)
  std::uint16_t local_port = 0;           ///< this end's receive port; 0: an ephemeral one
  std::string peer_address = "127.0.0.1"; ///< the other end's IPv4 address
  std::uint16_t peer_port = 0;            ///< the other end's receive port; 0: setPeerPort() later
  int max_drain = 64;                     ///< datagrams read per receive() at most [1, 4096]
};

/// Throws std::invalid_argument naming the field, its value, unit and range (std::runtime_error
/// for an address that is not a dotted quad).
void validate(const UdpLinkSettings& settings);

/// The first-order smoothing of the round trip (docs/protocols.md §4.5) [ns].
inline constexpr Nanoseconds kRoundTripTimeConstant = 100 * kMillisecond;

/// What one end has seen since configure().
struct UdpLinkCounters {
  std::uint64_t received = 0;            ///< messages accepted (each newer than the one before)
  wire::DropCounters dropped{};          ///< messages dropped, by reason (duplicates are stale)
  std::uint64_t receive_errors = 0;      ///< recvfrom errors other than EAGAIN
  std::uint64_t sent = 0;
  std::uint64_t send_errors = 0;         ///< EAGAIN, ENOBUFS, …: a lost datagram, never waited on
  std::uint64_t refused = 0;             ///< payloads the peer would drop (check()): not sent
  std::uint64_t round_trip_samples = 0;  ///< accepted messages that gave a round trip
};

/// Interface: hal::StationLink or hal::RobotLink.
template <class Interface>
class UdpLink final : public LifecycleDevice<Interface> {
 public:
  using Out = typename Interface::Sent;
  using In = typename Interface::Received;

  /// clock: the executive's; every stamp this end writes, and every arrival, is on it.
  UdpLink(UdpLinkSettings settings, const Clock& clock);

  const char* name() const override { return settings_.name.c_str(); }
  /// Binds the socket.
  Status configure() override;
  /// Forgets what the peer sent before (what is queued is discarded), clears the measurements;
  /// ids keep counting, so the peer never takes this end's new messages for stale ones.
  Status activate() override;

  /// Stamps and sends one message; kError if not active or the payload fails check() (counted
  /// as refused). A full socket queue is a lost datagram (counted), not an error.
  Status send(const Out& message) override;
  /// The newest message, if one newer than the last returned has arrived; else kError and
  /// message untouched.
  Status receive(In& message) override;
  LinkQuality quality() const override;

  /// For a loop paced by the peer: true once a datagram is pending, false after timeout.
  bool waitReadable(Nanoseconds timeout) const;
  /// The peer's receive port, for set-ups that learn it after configure() (tests, relays).
  void setPeerPort(std::uint16_t port);

  const UdpLinkCounters& counters() const { return counters_; }
  /// The port this end's socket is bound to (after configure()).
  std::uint16_t localPort() const { return socket_.valid() ? net::localPort(socket_.get()) : 0; }
  /// When the newest accepted message arrived, on this end's clock [ns]; 0 before the first.
  Nanoseconds lastArrival() const { return arrival_; }

 private:
  void drain(Nanoseconds now);
  void sampleRoundTrip(Nanoseconds now);

  using LifecycleDevice<Interface>::lifecycle_;
  using LifecycleDevice<Interface>::fail;

  UdpLinkSettings settings_;
  const Clock& clock_;
  net::FileDescriptor socket_;
  sockaddr_in peer_{};

  std::array<std::uint8_t, linkwire::kMaxMessageSize + 1> receive_buffer_{};  // +1: a long one shows
  std::array<std::uint8_t, linkwire::kMaxMessageSize> send_buffer_{};
  std::uint64_t next_id_ = 1;
  std::uint64_t last_sent_id_ = 0;  // 0: nothing sent yet

  linkwire::Message<In> newest_{};
  bool have_newest_ = false;  // since activate()
  bool fresh_ = false;        // newest_ not returned yet
  Nanoseconds arrival_ = 0;   // of newest_

  bool have_round_trip_ = false;
  double round_trip_ = 0.0;   // smoothed [s]
  Nanoseconds last_sample_ = 0;
  wire::SuccessWindow success_;

  UdpLinkCounters counters_{};
};

extern template class UdpLink<StationLink>;
extern template class UdpLink<RobotLink>;

using UdpStationLink = UdpLink<StationLink>;
using UdpRobotLink = UdpLink<RobotLink>;

}  // namespace teleloco::hal
