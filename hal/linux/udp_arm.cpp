#include "hal/linux/udp_arm.h"

#include <sys/socket.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <stdexcept>

#include "hal/linux/realtime_clock.h"

namespace teleloco::hal {
namespace {

using armwire::DropReason;
using armwire::Kind;

constexpr int kMaxDrainPerTick = 64;  // the per-tick bound: a 1 kHz stream brings one or two

/// Reads one whole message of `kind` from the TCP stream; throws naming what and the reason.
template <class Message>
Message receiveTcp(int fd, Kind kind, Nanoseconds timeout, const char* what) {
  std::array<std::uint8_t, armwire::kMaxMessageSize> buffer{};
  const wire::Bytes bytes(buffer);
  net::readExact(fd, bytes.first(armwire::kHeaderSize), timeout, what);
  DropReason reason = DropReason::kNone;
  const std::size_t size = armwire::lengthFromHeader(bytes.first(armwire::kHeaderSize), kind, false, reason);
  if (size == 0) throw std::runtime_error(std::string(what) + ": " + armwire::toString(reason) + " reply");
  net::readExact(fd, bytes.subspan(armwire::kHeaderSize, size - armwire::kHeaderSize), timeout, what);
  Message message;
  reason = armwire::decode(bytes.first(size), message);
  if (reason != DropReason::kNone) {
    throw std::runtime_error(std::string(what) + ": " + armwire::toString(reason) + " reply");
  }
  return message;
}

template <class Message>
void sendTcp(int fd, const Message& message, Nanoseconds timeout, const char* what) {
  std::array<std::uint8_t, armwire::kMaxMessageSize> buffer{};
  const std::size_t size = armwire::encode(message, buffer);
  net::writeAll(fd, wire::ConstBytes(buffer).first(size), timeout, what);
}

void requireRange(const char* field, double value, double low, double high, const char* unit) {
  if (!(value >= low && value <= high)) {
    throw std::invalid_argument("arm setting " + std::string(field) + " = " + std::to_string(value) +
                                " " + unit + " is outside [" + std::to_string(low) + ", " +
                                std::to_string(high) + "]");
  }
}

double toMs(Nanoseconds t) { return static_cast<double>(t) / static_cast<double>(kMillisecond); }

const char* toString(armwire::ReplyStatus status) {
  switch (status) {
    case armwire::ReplyStatus::kDone: return "done";
    case armwire::ReplyStatus::kRefused: return "refused in the arm's present mode";
    case armwire::ReplyStatus::kUnknown: return "unknown to the arm";
  }
  return "?";
}

}  // namespace

void validate(const UdpArmSettings& s) {
  (void)net::endpoint(s.address, s.port);          // throws on a malformed address
  (void)net::endpoint(s.local_address, s.local_udp_port);
  if (s.port == 0) throw std::invalid_argument("arm setting port = 0 is outside [1, 65535]");
  requireRange("connect_timeout", toMs(s.connect_timeout), 10, 60000, "ms");
  requireRange("request_timeout", toMs(s.request_timeout), 10, 60000, "ms");
  requireRange("first_state_timeout", toMs(s.first_state_timeout), 10, 60000, "ms");
  requireRange("period", toMs(s.period), 0.1, 100, "ms");
  requireRange("lost_state_limit", s.lost_state_limit, 2, 1000, "periods");
}

UdpArm::UdpArm(UdpArmSettings settings, const Clock& clock)
    : settings_(std::move(settings)), clock_(clock) {
  validate(settings_);
}

UdpArm::~UdpArm() {
  if (lifecycle_.active()) (void)deactivate();
}

Status UdpArm::configure() {
  if (lifecycle_.state() != DeviceState::kUnconfigured) return fail("configure", "not unconfigured");
  clearError();
  const char* step = "open the UDP socket";
  try {
    udp_ = net::openUdp(net::endpoint(settings_.local_address, settings_.local_udp_port));
    // A measurement, not a function: without stamps a loop paced by this arm measures no wake-up
    // latency (newestArrivalRealtime() stays 0), and everything else works alike.
    (void)net::enableArrivalStamps(udp_.get());
    step = "connect";
    const sockaddr_in arm = net::endpoint(settings_.address, settings_.port);
    tcp_ = net::connectTcp(arm, settings_.connect_timeout);
    const std::uint16_t announced = settings_.announce_udp_port != 0 ? settings_.announce_udp_port
                                                                     : net::localPort(udp_.get());
    sendTcp(tcp_.get(), armwire::ConnectMessage{armwire::kVersion, announced}, settings_.connect_timeout,
            "send Connect");
    const auto reply = receiveTcp<armwire::ConnectReplyMessage>(tcp_.get(), Kind::kConnectReply,
                                                                settings_.connect_timeout, "ConnectReply");
    if (reply.status == armwire::ConnectStatus::kIncompatibleVersion) {
      disconnect();
      return fail("connect", "the arm at %s speaks protocol version %u, this controller %u",
                  net::toString(arm).c_str(), reply.arm_version, armwire::kVersion);
    }
    if (reply.status == armwire::ConnectStatus::kBusy) {
      disconnect();
      return fail("connect", "the arm at %s is busy with another controller", net::toString(arm).c_str());
    }
    arm_udp_ = net::endpoint(settings_.address,
                             settings_.arm_udp_port != 0 ? settings_.arm_udp_port : reply.udp_port);
  } catch (const std::exception& e) {
    disconnect();
    return fail(step, "%s", e.what());
  }
  counters_ = {};
  return lifecycle_.configure();
}

Status UdpArm::activate() {
  if (lifecycle_.state() != DeviceState::kInactive) return fail("activate", "not configured");
  clearError();
  try {
    const armwire::ReplyStatus status = request(armwire::RequestKind::kStartTorque);
    if (status != armwire::ReplyStatus::kDone) {
      return fail("start torque control", "the request was %s (mode %u, errors 0x%x)", toString(status),
                  static_cast<unsigned>(newest_.mode), newest_.errors);
    }
  } catch (const std::exception& e) {
    return fail("start torque control", "%s", e.what());
  }
  // States sent before the start say idle: wait for one in torque control.
  have_state_ = false;
  link_lost_ = false;
  received_ids_.clear();
  last_answered_ = 0;
  const Nanoseconds deadline = clock_.now() + settings_.first_state_timeout;
  while (true) {  // bounded by the deadline
    drainStates();
    if (have_state_ && newest_.mode == armwire::ArmMode::kTorque) break;
    const Nanoseconds remaining = deadline - clock_.now();
    if (remaining <= 0) {
      return fail("first state", "no state in torque control within %.0f ms (%llu states seen, %llu dropped)",
                  toMs(settings_.first_state_timeout),
                  static_cast<unsigned long long>(counters_.states_accepted),
                  static_cast<unsigned long long>(counters_.dropped.total()));
    }
    (void)net::waitReadable(udp_.get(), remaining < kMillisecond ? remaining : kMillisecond);
  }
  last_arrival_ = clock_.now();
  return lifecycle_.activate();
}

Status UdpArm::deactivate() {
  if (!lifecycle_.active()) return fail("deactivate", "not active");
  try {
    (void)request(armwire::RequestKind::kStopTorque);
  } catch (const std::exception& e) {
    (void)lifecycle_.deactivate();
    return fail("stop torque control", "%s", e.what());
  }
  return lifecycle_.deactivate();
}

void UdpArm::onError() {
  if (tcp_.valid()) {
    // One non-blocking send of a fixed-size message: no wait, no allocation.
    std::array<std::uint8_t, armwire::kRequestSize> buffer{};
    const std::size_t size =
        armwire::encode(armwire::RequestMessage{next_request_id_++, armwire::RequestKind::kStopTorque}, buffer);
    (void)::send(tcp_.get(), buffer.data(), size, MSG_DONTWAIT | MSG_NOSIGNAL);
  }
  lifecycle_.fault();
}

Status UdpArm::resetReflex() {
  if (!tcp_.valid()) return fail("reset reflex", "not connected");
  clearError();
  try {
    // Replies to requests sent without waiting (onError's stop) come first: skip them.
    const armwire::ReplyStatus status = request(armwire::RequestKind::kResetReflex);
    if (status != armwire::ReplyStatus::kDone) return fail("reset reflex", "the request was %s", toString(status));
  } catch (const std::exception& e) {
    return fail("reset reflex", "%s", e.what());
  }
  if (lifecycle_.active()) (void)lifecycle_.deactivate();
  if (lifecycle_.state() == DeviceState::kFault) (void)lifecycle_.recover();
  return Status::kOk;
}

Status UdpArm::recover() {
  if (!tcp_.valid()) return fail("recover", "not connected (the arm needs a restart of the program)");
  drainStates();
  if (newest_.mode == armwire::ArmMode::kReflex) {
    if (resetReflex() != Status::kOk) return Status::kError;  // it names what refused
  }
  if (lifecycle_.active()) (void)deactivate();  // a released arm is idle: stop is always done
  if (lifecycle_.state() == DeviceState::kFault) (void)lifecycle_.recover();
  return activate();
}

armwire::ReplyStatus UdpArm::request(armwire::RequestKind kind) {
  const std::uint32_t id = next_request_id_++;
  sendTcp(tcp_.get(), armwire::RequestMessage{id, kind}, settings_.request_timeout, "send Request");
  for (int skipped = 0; skipped < 8; ++skipped) {  // earlier unanswered requests, bounded
    const auto reply = receiveTcp<armwire::ReplyMessage>(tcp_.get(), Kind::kReply, settings_.request_timeout, "Reply");
    if (reply.id == id) return reply.status;
  }
  throw std::runtime_error("Reply: no answer to request " + std::to_string(id));
}

void UdpArm::disconnect() {
  tcp_.reset();
  udp_.reset();
}

bool UdpArm::waitForState(Nanoseconds timeout) {
  const auto unanswered = [&] { return have_state_ && armwire::newer(newest_.id, last_answered_); };
  const Nanoseconds deadline = monotonicNow() + timeout;  // real time: the socket's
  for (int i = 0; i < kMaxWakeups; ++i) {
    if (unanswered()) return true;
    const Nanoseconds left = deadline - monotonicNow();
    if (left <= 0 || !net::waitReadable(udp_.get(), left)) return false;
    drainStates();
  }
  // A flood: the rest of the wait is slept, not spun.
  const Nanoseconds left = deadline - monotonicNow();
  if (left > 0) {
    const timespec t{static_cast<time_t>(left / kSecond), static_cast<long>(left % kSecond)};
    ::nanosleep(&t, nullptr);
  }
  drainStates();
  return unanswered();
}

void UdpArm::recordIds(std::uint64_t id) {
  const std::uint64_t gap = have_state_ ? id - newest_.id - 1 : 0;  // ids skipped since the newest
  counters_.states_lost += gap;
  received_ids_.recordFailures(gap);
  received_ids_.record(true);
}

void UdpArm::drainStates() {
  for (int i = 0; i < kMaxDrainPerTick; ++i) {
    Nanoseconds arrival = 0;
    sockaddr_in from{};
    const long n = net::receiveStampedDatagram(udp_.get(), receive_buffer_, arrival, &from);
    if (n == -EAGAIN) return;
    if (n < 0) {
      ++counters_.receive_errors;
      return;
    }
    // Only the arm's own socket (where commands go) sends states: anyone else's is foreign,
    // however well-formed — one forged state with a huge id would make every real one stale.
    if (!net::sameEndpoint(from, arm_udp_)) {
      counters_.dropped.count(DropReason::kForeign);
      continue;
    }
    const std::size_t size = static_cast<std::size_t>(n);  // cut to the buffer (net::receiveDatagram)
    armwire::StateMessage message;
    const DropReason reason = armwire::decode(wire::ConstBytes(receive_buffer_).first(size), message);
    if (reason != DropReason::kNone) {
      counters_.dropped.count(reason);
      continue;
    }
    if (have_state_ && !armwire::newer(message.id, newest_.id)) {
      counters_.dropped.count(DropReason::kStale);
      continue;
    }
    recordIds(message.id);
    const Nanoseconds now = clock_.now();
    if (have_state_) counters_.longest_gap = std::max(counters_.longest_gap, now - last_arrival_);
    newest_ = message;
    have_state_ = true;
    last_arrival_ = now;
    newest_arrival_realtime_ = arrival;
    ++counters_.states_accepted;
  }
}

Status UdpArm::read(ArmState& state) {
  if (!lifecycle_.active()) {
    state.faults |= kFaultNotActive;
    return Status::kError;
  }
  drainStates();
  const Nanoseconds now = clock_.now();
  if (!link_lost_ && now - last_arrival_ > settings_.lost_state_limit * settings_.period) {
    link_lost_ = true;  // latched until the next activate()
    ++counters_.link_lost;
  }
  state.q = newest_.q;
  state.dq = newest_.dq;
  state.tau_measured = newest_.tau_measured;
  state.stamp = last_arrival_;
  state.sequence = newest_.id;
  state.faults = kFaultNone;
  if (link_lost_) state.faults |= kFaultLinkLost;
  if (newest_.mode != armwire::ArmMode::kTorque || (newest_.errors & armwire::kErrorCommunication) != 0) {
    state.faults |= kFaultDriveError;  // a reflex, or the arm left torque control
  }
  state.command_success_rate = newest_.success_rate;
  state.states_lost = counters_.states_lost;
  return Status::kOk;
}

Status UdpArm::write(const ArmCommand& command) {
  if (!lifecycle_.active()) return Status::kError;
  // The state is answered once an answer was attempted, sent or not: a send that fails (ENOBUFS,
  // ENETUNREACH) or a torque refused must not leave it unanswered, or waitForState would return
  // at once, every time, and the loop spin.
  last_answered_ = command.sequence;
  armwire::CommandMessage message;
  message.echo = command.sequence;
  message.flags = command.release ? armwire::kFlagFinished : 0;
  for (std::size_t i = 0; i < message.tau.size(); ++i) {
    if (!std::isfinite(command.tau[i])) {
      ++counters_.commands_refused;  // the arm keeps its last torque; the safety stage decides
      return Status::kError;
    }
    message.tau[i] = command.tau[i];
  }
  const std::size_t size = armwire::encode(message, send_buffer_);
  if (net::sendDatagram(udp_.get(), wire::ConstBytes(send_buffer_).first(size), arm_udp_) != 0) {
    ++counters_.send_errors;
    return Status::kOk;  // a full queue is a lost datagram: the link quality shows it
  }
  ++counters_.commands_sent;
  return Status::kOk;
}

}  // namespace teleloco::hal
