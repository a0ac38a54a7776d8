#include "sim_hal/devices/arm_server.h"

#include <arpa/inet.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace teleloco::sim {
namespace {

namespace aw = teleloco::armwire;
using aw::DropReason;
using aw::Kind;
using teleloco::wire::Bytes;
using teleloco::wire::ConstBytes;

constexpr int kMaxCommandsPerCycle = 64;  // the per-cycle bound on draining the UDP socket

}  // namespace

void validate(const ArmServerSettings& s) {
  if (s.lost_command_limit < 2 || s.lost_command_limit > 1000) {
    throw std::invalid_argument("arm server setting lost_command_limit = " + std::to_string(s.lost_command_limit) +
                                " cycles is outside [2, 1000]");
  }
  if (s.connect_cycles < 10 || s.connect_cycles > 60000) {
    throw std::invalid_argument("arm server setting connect_cycles = " + std::to_string(s.connect_cycles) +
                                " cycles is outside [10, 60000]");
  }
  for (std::size_t i = 0; i < s.tau_max.size(); ++i) {
    if (!(s.tau_max[i] > 0.0) || !std::isfinite(s.tau_max[i])) {
      throw std::invalid_argument("arm server setting tau_max[" + std::to_string(i) + "] must be a positive N·m");
    }
  }
}

ArmServer::ArmServer(ArmServerSettings settings, ArmPlant& plant)
    : settings_(std::move(settings)), plant_(plant) {
  validate(settings_);
  listener_ = teleloco::net::listenTcp(teleloco::net::endpoint(settings_.address, settings_.port));
  udp_ = teleloco::net::openUdp(teleloco::net::endpoint(settings_.address, settings_.udp_port));
  tcp_port_ = teleloco::net::localPort(listener_.get());
  udp_port_ = teleloco::net::localPort(udp_.get());
}

float ArmServer::successRate() const {
  return mode_ == aw::ArmMode::kTorque ? static_cast<float>(commands_.rate()) : 0.0f;
}

void ArmServer::dropClient() {
  client_.reset();
  tcp_filled_ = 0;
  streaming_ = false;
  if (mode_ == aw::ArmMode::kTorque) mode_ = aw::ArmMode::kIdle;  // nobody commands it any more
}

void ArmServer::reply(std::uint32_t id, aw::ReplyStatus status) {
  std::array<std::uint8_t, aw::kReplySize> buffer{};
  const std::size_t size = aw::encode(aw::ReplyMessage{id, status}, buffer);
  // 15 bytes into an idle TCP socket's buffer: a short or failed send means the peer is gone.
  if (::send(client_.get(), buffer.data(), size, MSG_DONTWAIT | MSG_NOSIGNAL) != static_cast<long>(size)) {
    dropClient();
  }
}

void ArmServer::serviceTcp() {
  // A second controller is told busy and closed; the first keeps the arm.
  for (int i = 0; i < 4; ++i) {  // bounded: a few pending connections per cycle
    teleloco::net::FileDescriptor incoming(::accept4(listener_.get(), nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC));
    if (!incoming.valid()) break;
    if (!client_.valid()) {
      client_ = std::move(incoming);
      tcp_filled_ = 0;
      cycles_unconnected_ = 0;
      continue;
    }
    std::array<std::uint8_t, aw::kConnectReplySize> buffer{};
    const std::size_t size = aw::encode(aw::ConnectReplyMessage{aw::ConnectStatus::kBusy, aw::kVersion, 0}, buffer);
    (void)::send(incoming.get(), buffer.data(), size, MSG_DONTWAIT | MSG_NOSIGNAL);
    ++counters_.rejected_connections;
  }
  if (!client_.valid()) return;
  // A client that never says Connect would hold the arm for good: it has connect_cycles to.
  if (!streaming_ && ++cycles_unconnected_ > settings_.connect_cycles) {
    ++counters_.connect_timeouts;
    dropClient();
    return;
  }
  const long n = ::recv(client_.get(), tcp_buffer_.data() + tcp_filled_, tcp_buffer_.size() - tcp_filled_, MSG_DONTWAIT);
  if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
    dropClient();
    return;
  }
  if (n > 0) tcp_filled_ += static_cast<std::size_t>(n);
  while (client_.valid() && tcp_filled_ >= aw::kHeaderSize) {  // bounded: each pass consumes a message
    const ConstBytes pending = ConstBytes(tcp_buffer_).first(tcp_filled_);
    const std::uint8_t kind = teleloco::wire::getU8(pending, 3);
    const bool connect = kind == static_cast<std::uint8_t>(Kind::kConnect);
    if (connect && teleloco::wire::getU16(pending, 0) == aw::kMagic && teleloco::wire::getU8(pending, 2) != aw::kVersion) {
      std::array<std::uint8_t, aw::kConnectReplySize> buffer{};
      const std::size_t size =
          aw::encode(aw::ConnectReplyMessage{aw::ConnectStatus::kIncompatibleVersion, aw::kVersion, 0}, buffer);
      (void)::send(client_.get(), buffer.data(), size, MSG_DONTWAIT | MSG_NOSIGNAL);
      ++counters_.rejected_connections;
      dropClient();
      return;
    }
    DropReason reason = DropReason::kNone;
    const std::size_t size = aw::lengthFromHeader(pending.first(aw::kHeaderSize),
                                                  connect ? Kind::kConnect : Kind::kRequest, false, reason);
    if (size == 0) {  // a stream out of step cannot be resynchronised: close it
      counters_.dropped.count(reason);
      dropClient();
      return;
    }
    if (tcp_filled_ < size) return;
    handleTcpMessage(pending.first(size));
    // A message that closed the connection (bad checksum, port 0, a failed reply) emptied the
    // buffer with it: nothing is left to consume.
    if (!client_.valid()) return;
    std::memmove(tcp_buffer_.data(), tcp_buffer_.data() + size, tcp_filled_ - size);
    tcp_filled_ -= size;
  }
}

void ArmServer::handleTcpMessage(ConstBytes message) {
  if (teleloco::wire::getU8(message, 3) == static_cast<std::uint8_t>(Kind::kConnect)) {
    aw::ConnectMessage connect;
    if (const DropReason r = aw::decode(message, connect); r != DropReason::kNone) {
      counters_.dropped.count(r);
      dropClient();
      return;
    }
    sockaddr_in peer{};
    socklen_t size = sizeof peer;
    ::getpeername(client_.get(), reinterpret_cast<sockaddr*>(&peer), &size);
    peer.sin_port = htons(connect.udp_port);
    state_destination_ = peer;
    streaming_ = true;
    std::array<std::uint8_t, aw::kConnectReplySize> buffer{};
    const std::size_t n = aw::encode(aw::ConnectReplyMessage{aw::ConnectStatus::kAccepted, aw::kVersion, udp_port_}, buffer);
    if (::send(client_.get(), buffer.data(), n, MSG_DONTWAIT | MSG_NOSIGNAL) != static_cast<long>(n)) dropClient();
    return;
  }
  aw::RequestMessage request;
  if (const DropReason r = aw::decode(message, request); r != DropReason::kNone) {
    counters_.dropped.count(r);
    dropClient();
    return;
  }
  switch (request.request) {
    case aw::RequestKind::kStartTorque:
      if (mode_ == aw::ArmMode::kReflex || !streaming_) {
        reply(request.id, aw::ReplyStatus::kRefused);
        return;
      }
      mode_ = aw::ArmMode::kTorque;
      last_applied_echo_ = last_sent_id_;  // only commands answering later states are fresh
      started_ = true;                     // no command can be due before the next state
      missed_in_row_ = 0;
      commands_.clear();
      reply(request.id, aw::ReplyStatus::kDone);
      return;
    case aw::RequestKind::kStopTorque:
      if (mode_ == aw::ArmMode::kTorque) mode_ = aw::ArmMode::kIdle;
      reply(request.id, aw::ReplyStatus::kDone);
      return;
    case aw::RequestKind::kResetReflex:
      if (mode_ != aw::ArmMode::kReflex) {
        reply(request.id, aw::ReplyStatus::kRefused);
        return;
      }
      mode_ = aw::ArmMode::kIdle;
      errors_ = 0;
      reply(request.id, aw::ReplyStatus::kDone);
      return;
  }
  reply(request.id, aw::ReplyStatus::kUnknown);
}

void ArmServer::receiveCommands() {
  fresh_ = false;
  for (int i = 0; i < kMaxCommandsPerCycle; ++i) {
    sockaddr_in from{};
    const long n = teleloco::net::receiveDatagram(udp_.get(), udp_buffer_, &from);
    if (n < 0) return;  // none pending (or an error: the cycle goes on without)
    // Commands come from where the states go (the client's announced port), from no one else.
    if (!streaming_ || !teleloco::net::sameEndpoint(from, state_destination_)) {
      counters_.dropped.count(DropReason::kForeign);
      continue;
    }
    const std::size_t size = static_cast<std::size_t>(n);  // cut to the buffer (net::receiveDatagram)
    aw::CommandMessage command;
    const DropReason reason = aw::decode(ConstBytes(udp_buffer_).first(size), command);
    if (reason != DropReason::kNone) {
      counters_.dropped.count(reason);
      continue;
    }
    // Fresh: answers a state that was sent, newer than the one the last applied command (and
    // this cycle's best so far) answered.
    const std::uint64_t newest_answered = fresh_ ? candidate_.echo : last_applied_echo_;
    const bool fresh = mode_ == aw::ArmMode::kTorque && aw::newer(command.echo, newest_answered) &&
                       !aw::newer(command.echo, last_sent_id_);
    if (!fresh) {
      counters_.dropped.count(DropReason::kStale);
      continue;
    }
    candidate_ = command;
    fresh_ = true;
  }
}

void ArmServer::enterReflex() {
  mode_ = aw::ArmMode::kReflex;
  errors_ |= aw::kErrorCommunication;
  ++counters_.reflexes;
}

void ArmServer::applyCommands() {
  serviceTcp();
  receiveCommands();
  ++counters_.cycles;
  errors_ &= ~aw::kErrorTorqueLimit;  // a per-cycle bit
  bool finished = false;
  if (mode_ == aw::ArmMode::kTorque && started_) {
    hold_.torque(plant_, tau_);  // nothing answers yet: hold until the first command
  } else if (mode_ == aw::ArmMode::kTorque) {
    ++counters_.torque_cycles;
    commands_.record(fresh_);
    if (fresh_) {
      ++counters_.fresh_commands;
      missed_in_row_ = 0;
      last_applied_echo_ = candidate_.echo;
      hold_.release();
      bool clipped = false;
      for (std::size_t i = 0; i < tau_.size(); ++i) {
        const double limit = settings_.tau_max[i];
        clipped = clipped || std::abs(candidate_.tau[i]) > limit;
        tau_[i] = std::clamp(candidate_.tau[i], -limit, limit);
      }
      if (clipped) {
        errors_ |= aw::kErrorTorqueLimit;
        ++counters_.clipped;
      }
      finished = (candidate_.flags & aw::kFlagFinished) != 0;
    } else {
      ++counters_.missed_commands;  // the last torque again
      if (++missed_in_row_ >= settings_.lost_command_limit) enterReflex();
    }
  }
  if (mode_ != aw::ArmMode::kTorque) hold_.torque(plant_, tau_);
  plant_.apply(tau_);
  if (finished) mode_ = aw::ArmMode::kIdle;
}

bool ArmServer::waitForCommand(hal::Nanoseconds timeout) const {
  return teleloco::net::waitReadable(udp_.get(), timeout);
}

void ArmServer::sendState(hal::Nanoseconds now) {
  const std::uint64_t id = next_id_++;  // the arm's tick runs whether or not anyone listens
  if (!client_.valid() || !streaming_) return;
  aw::StateMessage state;
  state.id = id;
  state.stamp = now;
  plant_.sample(state.q, state.dq, state.tau_measured);
  state.tau_applied = tau_;
  state.errors = errors_;
  state.mode = mode_;
  state.success_rate = successRate();
  if (mode_ == aw::ArmMode::kTorque) started_ = false;
  std::array<std::uint8_t, aw::kStateSize> buffer{};
  const std::size_t size = aw::encode(state, buffer);
  if (teleloco::net::sendDatagram(udp_.get(), ConstBytes(buffer).first(size), state_destination_) != 0) {
    ++counters_.send_errors;
  }
  last_sent_id_ = id;
  ++counters_.states_sent;
}

}  // namespace teleloco::sim
