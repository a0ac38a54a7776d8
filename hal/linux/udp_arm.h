#pragma once
/// @file udp_arm.h
/// The hal::Arm backend for a real arm over the FCI-like protocol of docs/protocols.md §1: a TCP
/// connection for requests, a 1 kHz UDP state stream answered by one command per state.
/// configure() opens the sockets and connects (version check); activate() starts torque control
/// and waits for the first state in torque mode; read()/write() are the per-tick path — they
/// never block, never allocate and never throw; every malformed or stale state is dropped and
/// counted by reason.

#include <array>
#include <cstdint>
#include <string>

#include "hal/arm.h"
#include "hal/clock.h"
#include "hal/linux/arm_wire.h"
#include "hal/linux/socket.h"
#include "hal/linux/success_window.h"

namespace teleloco::hal {

struct UdpArmSettings {
  std::string name = "arm";                  ///< for messages ("follower arm", "leader arm")
  std::string address = "127.0.0.1";         ///< the arm's IPv4 address
  std::uint16_t port = armwire::kDefaultPort;///< the arm's TCP port
  std::string local_address = "0.0.0.0";     ///< where this side's UDP socket binds
  std::uint16_t local_udp_port = 0;          ///< 0: an ephemeral port
  /// Ports for a relay or port forwarding between the two ends: the state port announced to the
  /// arm (0: the bound one) and the port commands go to (0: the one the arm announces).
  std::uint16_t announce_udp_port = 0;
  std::uint16_t arm_udp_port = 0;
  Nanoseconds connect_timeout = kSecond;     ///< TCP connect and ConnectReply [ns]
  Nanoseconds request_timeout = kSecond;     ///< a Request's Reply [ns]
  Nanoseconds first_state_timeout = kSecond; ///< the first state in torque control [ns]
  Nanoseconds period = kMillisecond;         ///< the arm's cycle [ns]
  int lost_state_limit = 20;                 ///< periods without a new state → kFaultLinkLost
};

/// Throws std::invalid_argument naming the field, its value, unit and range.
void validate(const UdpArmSettings& settings);

/// What the driver has seen since configure().
struct UdpArmCounters {
  std::uint64_t states_accepted = 0;
  std::uint64_t states_lost = 0;             ///< gaps in the accepted ids
  armwire::DropCounters dropped{};           ///< states dropped, by reason
  std::uint64_t receive_errors = 0;          ///< recvfrom errors other than EAGAIN
  std::uint64_t commands_sent = 0;
  std::uint64_t commands_refused = 0;        ///< non-finite torque: not sent
  std::uint64_t send_errors = 0;             ///< EAGAIN, ENOBUFS, …: counted, never waited on
  std::uint64_t link_lost = 0;               ///< times kFaultLinkLost was raised
  Nanoseconds longest_gap = 0;               ///< the longest time between two states accepted
};

class UdpArm final : public LifecycleDevice<Arm> {
 public:
  /// clock: the executive's; staleness is judged on it, never on the arm's stamps.
  UdpArm(UdpArmSettings settings, const Clock& clock);
  ~UdpArm() override;

  const char* name() const override { return settings_.name.c_str(); }
  Status configure() override;
  Status activate() override;
  Status deactivate() override;
  /// The safe output: asks the arm to stop torque control (it then holds itself), without
  /// waiting for the answer.
  void onError() override;

  Status read(ArmState& state) override;
  Status write(const ArmCommand& command) override;

  /// For a loop paced by the arm's stream: true as soon as a new, valid state from the arm is
  /// there that has not been answered yet; false once timeout has passed without one. A wake-up
  /// that brings no such state — a duplicate, a malformed or foreign datagram, a socket error —
  /// goes back to waiting: time is the clock's, never the number of wake-ups. Bounded: after
  /// kMaxWakeups fruitless wake-ups it sleeps out the rest of the timeout.
  bool waitForState(Nanoseconds timeout);
  static constexpr int kMaxWakeups = 256;
  /// Clears a reflex (a deliberate call, outside the loop); the arm returns to idle and the
  /// device to inactive, ready for activate().
  Status resetReflex();
  /// The arm back in torque control, as libfranka's automatic error recovery: a reflex reset over
  /// the protocol if the arm is in one, then torque control again (a released arm, idle, likewise).
  Status recover() override;

  const UdpArmCounters& counters() const { return counters_; }
  /// The port this side's UDP socket is bound to (after configure()).
  std::uint16_t localUdpPort() const { return udp_.valid() ? net::localPort(udp_.get()) : 0; }
  /// Fraction of the last 100 state ids that arrived [1].
  double stateRate() const { return received_ids_.rate(); }
  /// The newest state as the arm sent it.
  const armwire::StateMessage& armState() const { return newest_; }
  /// When the newest state reached this computer's socket, as the kernel stamped it [ns,
  /// CLOCK_REALTIME; net::realtimeNow()]; 0 before the first, or where the kernel stamps nothing
  /// (qemu-user). A loop paced by the arm measures its wake-up latency against it.
  Nanoseconds newestArrivalRealtime() const { return newest_arrival_realtime_; }

 private:
  void disconnect();
  armwire::ReplyStatus request(armwire::RequestKind kind);
  void drainStates();
  void recordIds(std::uint64_t id);

  UdpArmSettings settings_;
  const Clock& clock_;
  net::FileDescriptor udp_;
  net::FileDescriptor tcp_;
  sockaddr_in arm_udp_{};
  std::uint32_t next_request_id_ = 1;

  std::array<std::uint8_t, armwire::kMaxMessageSize + 1> receive_buffer_{};  // +1: a long one shows
  std::array<std::uint8_t, armwire::kCommandSize> send_buffer_{};
  armwire::StateMessage newest_{};
  bool have_state_ = false;
  std::uint64_t last_answered_ = 0;  // the echo of the last command sent
  Nanoseconds last_arrival_ = 0;
  Nanoseconds newest_arrival_realtime_ = 0;
  bool link_lost_ = false;

  wire::SuccessWindow received_ids_;  // of the last 100 ids, which arrived

  UdpArmCounters counters_{};
};

}  // namespace teleloco::hal
