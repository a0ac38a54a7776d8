#pragma once
/// @file link_peer.h
/// The far end of a link (docs/protocols.md §4) played from raw datagrams, for tests and fuzz
/// harnesses that craft what a UdpLink receives: its own session, the test key, and the rules of
/// §4.7 for what it names — the session of the newest datagram it heard from the link, with that
/// datagram's id and send time as the echo. So the first datagram it sends after hearing the link
/// binds it there (the handshake), and its later ones are in the bound session.

#include <cstdint>

#include "hal/linux/link_wire.h"

namespace teleloco::test {

/// The key every test link shares (a UdpLinkSettings' key is all zero unless a test sets it).
inline linkwire::Key testLinkKey() {
  linkwire::Key key;
  for (std::size_t i = 0; i < key.bytes.size(); ++i) key.bytes[i] = static_cast<std::uint8_t>(0xA5 ^ (7 * i));
  return key;
}

class LinkPeer {
 public:
  explicit LinkPeer(std::uint64_t session = 0x5E55'1011'0000'0001ull, linkwire::Key key = testLinkKey())
      : session_(session), key_(key) {}

  /// Remembers a datagram decoded from the link (what the next stamps name and echo).
  void heard(const linkwire::Stamps& stamps, hal::Nanoseconds arrival) {
    heard_ = stamps;
    heard_at_ = arrival;
  }
  /// Decodes a datagram from the link under the key and, if it is one, remembers it.
  template <class Message>
  wire::DropReason hear(wire::ConstBytes datagram, Message& out, hal::Nanoseconds arrival) {
    const wire::DropReason reason = linkwire::decode(datagram, key_, out);
    if (reason == wire::DropReason::kNone) heard(out.stamps, arrival);
    return reason;
  }

  /// The transport fields of the next datagram sent at now: the next id, naming what was heard.
  linkwire::Stamps next(hal::Nanoseconds now) {
    linkwire::Stamps s;
    s.sender_session = session_;
    s.receiver_session = heard_.sender_session;
    s.id = next_id_++;
    s.sent = now;
    s.echo = heard_.id;
    s.echo_sent = heard_.sent;
    s.hold = heard_.sender_session != 0 ? now - heard_at_ : 0;
    return s;
  }
  /// Fills the session fields of stamps a test wrote itself (ids, times, echoes kept).
  linkwire::Stamps inSession(linkwire::Stamps s) const {
    s.sender_session = session_;
    s.receiver_session = heard_.sender_session;
    return s;
  }

  /// Encodes a message under the key; returns its size.
  template <class Message>
  std::size_t encode(const Message& message, wire::Bytes out) const {
    return linkwire::encode(message, key_, out);
  }

  std::uint64_t session() const { return session_; }
  const linkwire::Key& key() const { return key_; }
  const linkwire::Stamps& lastHeard() const { return heard_; }

 private:
  std::uint64_t session_;
  linkwire::Key key_;
  std::uint64_t next_id_ = 1;
  linkwire::Stamps heard_{};
  hal::Nanoseconds heard_at_ = 0;
};

}  // namespace teleloco::test
