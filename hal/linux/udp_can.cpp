#include "hal/linux/udp_can.h"

#include <linux/sock_diag.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>

namespace teleloco::can {

UdpCanTransport::UdpCanTransport(const UdpCanSettings& settings)
    : fd_(net::openUdp(net::endpoint(settings.local_address, settings.local_port))),
      peer_(net::endpoint(settings.peer_address, settings.peer_port)) {}

void UdpCanTransport::setPeerPort(std::uint16_t port) { peer_.sin_port = htons(port); }

SendResult UdpCanTransport::send(const Frame& frame) {
  if (!isStandardDataFrame(frame)) {
    ++counters_.refused;
    return SendResult::kError;
  }
  if (peer_.sin_port == 0) {
    ++counters_.send_errors;
    return SendResult::kError;
  }
  const std::size_t size = udpcan::encode(frame, send_buffer_);
  const int error = -net::sendDatagram(fd_.get(), wire::ConstBytes(send_buffer_).first(size), peer_);
  if (error == 0) {
    ++counters_.sent;
    return SendResult::kOk;
  }
  const SendResult result = sendResultOf(error);
  if (result == SendResult::kQueueFull) {
    ++counters_.queue_full;
  } else {
    ++counters_.send_errors;
  }
  return result;
}

bool UdpCanTransport::receive(Frame& frame) {
  for (int i = 0; i < kMaxSkippedPerReceive; ++i) {
    sockaddr_in from{};
    const long n = net::receiveDatagram(fd_.get(), receive_buffer_, &from);
    if (n < 0) {
      if (n == -EAGAIN) {
        readKernelDrops();
      } else {
        ++counters_.receive_errors;
      }
      return false;
    }
    ++counters_.datagrams;
    if (!fromPeer(from)) {
      ++counters_.foreign;
      continue;
    }
    const std::size_t size = static_cast<std::size_t>(n);  // cut to the buffer (net::receiveDatagram)
    Frame in;
    const udpcan::DropReason reason = udpcan::decode(wire::ConstBytes(receive_buffer_).first(size), in);
    if (reason != udpcan::DropReason::kNone) {
      counters_.dropped.count(reason);
      continue;
    }
    if (in.id & kErrorFlag) {  // a bridge's error frame: no bus state of ours to change
      ++status_.error_frames;
      continue;
    }
    if (!isStandardDataFrame(in)) {  // extended or remote: not CANopen's, as on SocketCAN
      ++counters_.skipped;
      continue;
    }
    frame = in;
    ++counters_.received;
    return true;
  }
  return false;
}

bool UdpCanTransport::fromPeer(const sockaddr_in& from) const {
  return net::sameEndpoint(from, peer_);
}

void UdpCanTransport::readKernelDrops() {
  std::array<std::uint32_t, SK_MEMINFO_VARS> info{};
  socklen_t size = sizeof info;
  if (::getsockopt(fd_.get(), SOL_SOCKET, SO_MEMINFO, info.data(), &size) == 0 &&
      size > SK_MEMINFO_DROPS * sizeof(std::uint32_t)) {
    status_.rx_overflow = info[SK_MEMINFO_DROPS];  // a 32-bit count in the kernel
  }
}

}  // namespace teleloco::can
