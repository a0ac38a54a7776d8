#include "hal/linux/can_transports.h"

#include <arpa/inet.h>
#include <net/if.h>

#include <algorithm>
#include <cctype>
#include <stdexcept>
#include <vector>

#include "hal/linux/socketcan.h"

namespace teleloco::can {
namespace {

constexpr const char* kUdpForms =
    "udp:LOCAL_PORT:PEER_ADDRESS:PEER_PORT or udp:LOCAL_ADDRESS:LOCAL_PORT:PEER_ADDRESS:PEER_PORT";

[[noreturn]] void refuse(const std::string& spec, const std::string& what) {
  throw std::invalid_argument("CAN transport '" + spec + "': " + what);
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = text.find(separator, start);
    fields.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) return fields;
    start = end + 1;
  }
}

std::uint16_t port(const std::string& spec, const std::string& field, const char* what, unsigned lowest) {
  const auto digit = [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; };
  const bool digits = !field.empty() && field.size() <= 5 && std::all_of(field.begin(), field.end(), digit);
  const unsigned long value = digits ? std::stoul(field) : 0;
  if (!digits || value < lowest || value > 65535) {
    refuse(spec, std::string(what) + " '" + field + "' is not a port number in " + std::to_string(lowest) + "–65535");
  }
  return static_cast<std::uint16_t>(value);
}

/// The address in network byte order.
in_addr address(const std::string& spec, const std::string& field, const char* what) {
  in_addr a{};
  if (::inet_pton(AF_INET, field.c_str(), &a) != 1) {
    refuse(spec, std::string(what) + " '" + field + "' is not an IPv4 address (a dotted quad such as 127.0.0.1)");
  }
  return a;
}

bool loopback(in_addr a) { return (ntohl(a.s_addr) >> 24) == 127; }

}  // namespace

TransportSpec parseTransportSpec(const std::string& spec) {
  TransportSpec parsed;
  if (spec.empty()) refuse(spec, "empty; expected a SocketCAN interface (can0, vcan0) or " + std::string(kUdpForms));
  if (spec.find(':') == std::string::npos) {
    if (spec.size() >= IFNAMSIZ) {
      refuse(spec, "a SocketCAN interface name has at most " + std::to_string(IFNAMSIZ - 1) + " characters");
    }
    for (const char c : spec) {
      if (c == '/' || std::isspace(static_cast<unsigned char>(c)) || !std::isprint(static_cast<unsigned char>(c))) {
        refuse(spec, "not a SocketCAN interface name (no '/', no white space)");
      }
    }
    parsed.kind = TransportSpec::Kind::kSocketCan;
    parsed.interface = spec;
    return parsed;
  }
  const std::vector<std::string> fields = split(spec, ':');
  if (fields[0] != "udp") {
    refuse(spec, "unknown transport '" + fields[0] + "' (expected " + kUdpForms +
                     ", or a SocketCAN interface name without a colon)");
  }
  if (fields.size() != 4 && fields.size() != 5) {
    refuse(spec, "expected " + std::string(kUdpForms) + ": 3 or 4 fields after 'udp:', not " +
                     std::to_string(fields.size() - 1));
  }
  const bool named_local = fields.size() == 5;
  const std::size_t at = named_local ? 2 : 1;  // the local port's field
  parsed.kind = TransportSpec::Kind::kUdp;
  UdpCanSettings& udp = parsed.udp;
  udp.local_port = port(spec, fields[at], "local port", 0);
  const in_addr peer = address(spec, fields[at + 1], "peer address");
  udp.peer_address = fields[at + 1];
  udp.peer_port = port(spec, fields[at + 2], "peer port", 1);
  if (named_local) {
    (void)address(spec, fields[1], "local address");
    udp.local_address = fields[1];
  } else {
    udp.local_address = loopback(peer) ? "127.0.0.1" : "0.0.0.0";
  }
  return parsed;
}

std::unique_ptr<Transport> openTransport(const std::string& spec) {
  const TransportSpec parsed = parseTransportSpec(spec);
  if (parsed.kind == TransportSpec::Kind::kSocketCan) return std::make_unique<SocketCanTransport>(parsed.interface);
  try {
    return std::make_unique<UdpCanTransport>(parsed.udp);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("CAN transport '" + spec + "': " + e.what());
  }
}

}  // namespace teleloco::can
