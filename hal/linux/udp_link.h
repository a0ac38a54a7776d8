#pragma once
/// @file udp_link.h
/// The UDP transport of the leader–follower link (docs/protocols.md §4): one class for both ends,
/// UdpStationLink (sends Commands, receives Statuses) and UdpRobotLink (the reverse). configure()
/// binds the socket; send()/receive() are the per-tick path — they never block, never allocate
/// and never throw. Every datagram is authenticated under the pre-shared key and bound to the two
/// ends' sessions (§4.7): receive() drains the socket (at most max_drain datagrams), takes only
/// what comes from the configured peer's address and port with a valid tag, binds a peer session
/// by the handshake, keeps the newest message of the bound session by id, drops and counts every
/// foreign, forged, malformed, replayed, stale or duplicate one by reason, and measures the link: the round trip from the echoes (§4.5), smoothed, and the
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
  linkwire::Key key{};                    ///< the pre-shared key (hal/linux/link_key.h reads its file)
};

/// Throws std::invalid_argument naming the field, its value, unit and range (std::runtime_error
/// for an address that is not a dotted quad).
void validate(const UdpLinkSettings& settings);

/// The first-order smoothing of the round trip (docs/protocols.md §4.5) [ns].
inline constexpr Nanoseconds kRoundTripTimeConstant = 100 * kMillisecond;
/// The handshake (§4.7): a new peer session binds only by echoing a datagram of ours this recent.
inline constexpr Nanoseconds kHandshakeWindow = kSecond;
/// A bound peer session silent for longer than this yields the datagrams' naming to a candidate.
inline constexpr Nanoseconds kBoundSilence = 10 * kMillisecond;
/// Peer sessions an end remembers having left; they never bind again.
inline constexpr std::size_t kRetiredSessions = 8;

/// What one end has seen since configure().
struct UdpLinkCounters {
  std::uint64_t received = 0;            ///< messages accepted (each newer than the one before)
  wire::DropCounters dropped{};          ///< messages dropped, by reason (duplicates are stale)
  std::uint64_t receive_errors = 0;      ///< recvfrom errors other than EAGAIN
  std::uint64_t sent = 0;
  std::uint64_t send_errors = 0;         ///< EAGAIN, ENOBUFS, …: a lost datagram, never waited on
  std::uint64_t refused = 0;             ///< payloads the peer would drop (check()): not sent
  std::uint64_t round_trip_samples = 0;  ///< accepted messages that gave a round trip
  std::uint64_t bindings = 0;            ///< peer sessions bound by the handshake (§4.7)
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
  /// Discards what was queued while inactive and clears the measurements; the session, its ids,
  /// the peer's binding and its newest id are kept, so nothing the peer sent before is taken after.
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
  /// This end's session (§4.7), drawn at construction; the peer session it is bound to (0: none).
  std::uint64_t session() const { return session_; }
  std::uint64_t boundSession() const { return bound_; }

 private:
  /// The newest datagram of one peer session: what this end's echoes refer to.
  struct Heard {
    std::uint64_t session = 0;
    std::uint64_t id = 0;
    Nanoseconds sent = 0;     // on the peer's clock
    Nanoseconds arrival = 0;  // on ours
  };

  void drain(Nanoseconds now);
  /// The session checks of §4.7 on an authentic message; kNone: accept it (binding its session).
  wire::DropReason judgeSession(const linkwire::Stamps& stamps, Nanoseconds now);
  bool retired(std::uint64_t session) const;
  void sampleRoundTrip(Nanoseconds now);

  using LifecycleDevice<Interface>::lifecycle_;
  using LifecycleDevice<Interface>::fail;

  UdpLinkSettings settings_;
  const Clock& clock_;
  net::FileDescriptor socket_;
  sockaddr_in peer_{};

  std::array<std::uint8_t, linkwire::kMaxMessageSize + 1> receive_buffer_{};  // +1: a long one shows
  std::array<std::uint8_t, linkwire::kMaxMessageSize> send_buffer_{};
  const std::uint64_t session_;
  std::uint64_t next_id_ = 1;
  std::uint64_t last_sent_id_ = 0;  // 0: nothing sent yet

  std::uint64_t bound_ = 0;  // the peer session accepted from; 0: none yet
  std::array<std::uint64_t, kRetiredSessions> retired_{};
  std::size_t next_retired_ = 0;
  Heard candidate_{};        // the newest unbound peer session that named us or no one

  linkwire::Message<In> newest_{};  // of the bound session
  bool have_newest_ = false;  // since the binding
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
