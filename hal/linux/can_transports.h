#pragma once
/// @file can_transports.h
/// The CAN transport a program's configuration names, from one string (docs/protocols.md §2.6):
/// a SocketCAN interface ("can0", "vcan0": any name without a colon), or CAN over UDP
/// ("udp:LOCAL_PORT:PEER_ADDRESS:PEER_PORT", binding 127.0.0.1 when the peer is a loopback
/// address and 0.0.0.0 otherwise, or "udp:LOCAL_ADDRESS:LOCAL_PORT:PEER_ADDRESS:PEER_PORT").
/// Start-up only: parsing allocates and throws.

#include <memory>
#include <string>

#include "hal/linux/can_transport.h"
#include "hal/linux/udp_can.h"

namespace teleloco::can {

/// What a spec names.
struct TransportSpec {
  enum class Kind : std::uint8_t { kSocketCan, kUdp };
  Kind kind = Kind::kSocketCan;
  std::string interface;  ///< kSocketCan: the interface's name
  UdpCanSettings udp{};   ///< kUdp: both ends' addresses and ports
};

/// Parses without opening anything; throws std::invalid_argument naming the spec and what is
/// wrong with it.
TransportSpec parseTransportSpec(const std::string& spec);

/// Parses and opens. A malformed spec throws std::invalid_argument; a transport that cannot be
/// opened (no CAN in the kernel, no such interface, a port in use) std::runtime_error naming it
/// and the cause.
std::unique_ptr<Transport> openTransport(const std::string& spec);

}  // namespace teleloco::can
