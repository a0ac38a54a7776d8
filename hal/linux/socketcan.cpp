#include "hal/linux/socketcan.h"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace teleloco::can {
namespace {

static_assert(kExtendedFlag == CAN_EFF_FLAG && kRemoteFlag == CAN_RTR_FLAG && kErrorFlag == CAN_ERR_FLAG);
static_assert(kStandardIdMask == CAN_SFF_MASK && kExtendedIdMask == CAN_EFF_MASK);

[[noreturn]] void fail(const std::string& interface, const char* step, int error) {
  throw std::runtime_error("CAN interface " + interface + ": " + step + ": " + std::strerror(error));
}

}  // namespace

SocketCanTransport::SocketCanTransport(const std::string& interface) {
  if (interface.empty() || interface.size() >= IFNAMSIZ) {
    throw std::runtime_error("CAN interface '" + interface + "': the name must have 1 to 15 characters");
  }
  fd_ = net::FileDescriptor(::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW));
  if (!fd_.valid()) fail(interface, "socket(AF_CAN)", errno);
  ifreq request{};
  std::strncpy(request.ifr_name, interface.c_str(), IFNAMSIZ - 1);
  if (::ioctl(fd_.get(), SIOCGIFINDEX, &request) != 0) fail(interface, "find the interface", errno);
  const can_err_mask_t errors = CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_BUSOFF | CAN_ERR_RESTARTED;
  if (::setsockopt(fd_.get(), SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errors, sizeof errors) != 0) {
    fail(interface, "enable error frames", errno);
  }
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = request.ifr_ifindex;
  if (::bind(fd_.get(), reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) fail(interface, "bind", errno);
}

SendResult SocketCanTransport::send(const Frame& frame) {
  if (!isStandardDataFrame(frame)) return SendResult::kError;
  can_frame out{};
  out.can_id = frame.id;
  out.len = frame.dlc;
  std::memcpy(out.data, frame.data.data(), out.len);
  const long n = ::write(fd_.get(), &out, sizeof out);
  if (n == static_cast<long>(sizeof out)) return SendResult::kOk;
  return n < 0 ? sendResultOf(errno) : SendResult::kError;
}

bool SocketCanTransport::receive(Frame& frame) {
  for (int i = 0; i < kMaxSkippedPerReceive; ++i) {
    can_frame in{};
    const long n = ::read(fd_.get(), &in, sizeof in);
    if (n != static_cast<long>(sizeof in)) return false;  // none pending (EAGAIN) or an error
    if (in.can_id & CAN_ERR_FLAG) {
      noteErrorFrame(in.can_id & CAN_ERR_MASK, in.data);
      continue;
    }
    if (in.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG)) continue;  // not CANopen's: extended ids, remote frames
    frame.id = in.can_id & CAN_SFF_MASK;
    frame.dlc = in.len <= 8 ? in.len : 8;
    std::memcpy(frame.data.data(), in.data, 8);
    return true;
  }
  return false;
}

void SocketCanTransport::noteErrorFrame(std::uint32_t error_class, const std::uint8_t* data) {
  ++status_.error_frames;
  if (error_class & CAN_ERR_BUSOFF) status_.bus_off = true;
  if (error_class & CAN_ERR_RESTARTED) status_.bus_off = false;
  if (error_class & CAN_ERR_CRTL) {
    const std::uint8_t state = data[1];
    if (state & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) status_.error_passive = true;
    if (state & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) status_.error_warning = true;
    if (state & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)) ++status_.rx_overflow;
    if (state & CAN_ERR_CRTL_ACTIVE) status_.error_passive = status_.error_warning = false;
  }
}

}  // namespace teleloco::can
