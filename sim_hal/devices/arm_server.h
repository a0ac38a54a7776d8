#pragma once
/// @file arm_server.h
/// The arm's side of the protocol of docs/protocols.md §1: what a real arm's controller does,
/// in front of a simulated arm. It accepts one controller on TCP (version check, start / stop /
/// reset requests), streams the state over UDP every cycle and applies the newest fresh
/// command; a missing command reuses the last torque, `lost_command_limit` missing in a row
/// trigger the reflex (its own holding, ArmHold; communication-constraints error) until reset. Its clock
/// is the world's: the caller runs one cycle per arm millisecond and steps the physics between
/// applyCommands() and sendState(). Nothing in a cycle blocks or allocates.

#include <netinet/in.h>

#include <array>
#include <cstdint>
#include <string>

#include "hal/arm.h"
#include "hal/linux/arm_wire.h"
#include "hal/linux/socket.h"
#include "hal/linux/success_window.h"
#include "sim_hal/devices/arm_plant.h"

namespace teleloco::sim {

struct ArmServerSettings {
  std::string address = "127.0.0.1";           ///< bind address of both sockets
  std::uint16_t port = teleloco::armwire::kDefaultPort;  ///< TCP; 0: ephemeral (see tcpPort())
  std::uint16_t udp_port = 0;                  ///< commands; 0: ephemeral
  int lost_command_limit = 20;                 ///< cycles without a fresh command → reflex
  int connect_cycles = 2000;                   ///< a TCP client without a Connect this many cycles is closed
  hal::JointArray tau_max{87, 87, 87, 87, 12, 12, 12};           ///< [N·m]
};

/// Throws std::invalid_argument naming the field and its range.
void validate(const ArmServerSettings& settings);

struct ArmServerCounters {
  std::uint64_t cycles = 0;
  std::uint64_t torque_cycles = 0;        ///< cycles in torque control
  std::uint64_t fresh_commands = 0;       ///< cycles that applied a fresh command
  std::uint64_t missed_commands = 0;      ///< torque cycles that reused the last torque
  std::uint64_t reflexes = 0;
  std::uint64_t states_sent = 0;
  std::uint64_t send_errors = 0;
  std::uint64_t clipped = 0;              ///< commands clipped to τmax
  teleloco::armwire::DropCounters dropped{};  ///< commands and TCP messages dropped, by reason
  std::uint64_t rejected_connections = 0; ///< busy or wrong version
  std::uint64_t connect_timeouts = 0;     ///< clients closed for sending no Connect in connect_cycles
};

class ArmServer {
 public:
  /// Binds both sockets; throws std::runtime_error naming the address and the cause.
  ArmServer(ArmServerSettings settings, ArmPlant& plant);

  std::uint16_t tcpPort() const { return tcp_port_; }
  std::uint16_t udpPort() const { return udp_port_; }

  /// Steps 1–2 of the cycle: TCP requests, then the newest fresh command (or the last torque,
  /// or the holding torque) goes to the plant.
  void applyCommands();
  /// Step 4: samples the plant and sends the state with the next id (if a controller is
  /// connected). now: the world's time [ns].
  void sendState(hal::Nanoseconds now);
  /// Blocks until a datagram waits on the command socket, at most timeout: for a caller that
  /// runs a cycle when a command arrives (the benchmarks) rather than on the world's clock —
  /// every cycle without a fresh command counts toward the reflex.
  bool waitForCommand(hal::Nanoseconds timeout) const;

  teleloco::armwire::ArmMode mode() const { return mode_; }
  std::uint32_t errors() const { return errors_; }
  float successRate() const;  ///< 0 outside torque control
  bool connected() const { return client_.valid(); }
  const ArmServerCounters& counters() const { return counters_; }

 private:
  void serviceTcp();
  void handleTcpMessage(teleloco::wire::ConstBytes message);
  void reply(std::uint32_t id, teleloco::armwire::ReplyStatus status);
  void dropClient();
  void receiveCommands();
  void enterReflex();

  ArmServerSettings settings_;
  ArmPlant& plant_;
  teleloco::net::FileDescriptor listener_;
  teleloco::net::FileDescriptor udp_;
  teleloco::net::FileDescriptor client_;
  std::uint16_t tcp_port_ = 0;
  std::uint16_t udp_port_ = 0;
  sockaddr_in state_destination_{};
  bool streaming_ = false;

  std::array<std::uint8_t, 64> tcp_buffer_{};
  std::size_t tcp_filled_ = 0;
  int cycles_unconnected_ = 0;  ///< since the client was accepted, while it has sent no Connect
  std::array<std::uint8_t, teleloco::armwire::kMaxMessageSize + 1> udp_buffer_{};

  teleloco::armwire::ArmMode mode_ = teleloco::armwire::ArmMode::kIdle;
  std::uint32_t errors_ = 0;
  std::uint64_t next_id_ = 1;
  std::uint64_t last_sent_id_ = 0;
  std::uint64_t last_applied_echo_ = 0;
  teleloco::armwire::CommandMessage candidate_{};  ///< this cycle's newest fresh command
  bool fresh_ = false;
  bool started_ = false;         ///< torque control began this cycle: no state has asked for a command yet
  hal::JointArray tau_{};        ///< applied this cycle [N·m]
  ArmHold hold_;                 ///< its own holding whenever no command drives it
  int missed_in_row_ = 0;

  teleloco::wire::SuccessWindow commands_;  // of the last 100 torque cycles, which had a fresh command

  ArmServerCounters counters_{};
};

}  // namespace teleloco::sim
