#include "hal/linux/socket.h"

#include <algorithm>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "hal/linux/realtime_clock.h"

namespace teleloco::net {
namespace {

[[noreturn]] void fail(const std::string& what, int error) {
  throw std::runtime_error(what + ": " + std::strerror(error));
}

const sockaddr* asSockaddr(const sockaddr_in& a) { return reinterpret_cast<const sockaddr*>(&a); }

FileDescriptor openSocket(int type, const std::string& what) {
  FileDescriptor fd(::socket(AF_INET, type | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
  if (!fd.valid()) fail(what + ": socket", errno);
  return fd;
}

int pollTimeoutMs(hal::Nanoseconds remaining) {
  if (remaining <= 0) return 0;
  return static_cast<int>((remaining + hal::kMillisecond - 1) / hal::kMillisecond);
}

}  // namespace

FileDescriptor& FileDescriptor::operator=(FileDescriptor&& other) noexcept {
  if (this != &other) {
    reset();
    fd_ = other.release();
  }
  return *this;
}

int FileDescriptor::release() {
  const int fd = fd_;
  fd_ = -1;
  return fd;
}

void FileDescriptor::reset() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

sockaddr_in endpoint(const std::string& address, std::uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  if (::inet_pton(AF_INET, address.c_str(), &a.sin_addr) != 1) {
    throw std::runtime_error("'" + address + "' is not an IPv4 address");
  }
  return a;
}

std::string toString(const sockaddr_in& e) {
  char text[INET_ADDRSTRLEN] = {};
  ::inet_ntop(AF_INET, &e.sin_addr, text, sizeof text);
  return std::string(text) + ":" + std::to_string(ntohs(e.sin_port));
}

FileDescriptor openUdp(const sockaddr_in& local) {
  const std::string what = "UDP " + toString(local);
  FileDescriptor fd = openSocket(SOCK_DGRAM, what);
  if (::bind(fd.get(), asSockaddr(local), sizeof local) != 0) fail(what + ": bind", errno);
  return fd;
}

FileDescriptor listenTcp(const sockaddr_in& local) {
  const std::string what = "TCP " + toString(local);
  FileDescriptor fd = openSocket(SOCK_STREAM, what);
  const int on = 1;
  ::setsockopt(fd.get(), SOL_SOCKET, SO_REUSEADDR, &on, sizeof on);
  if (::bind(fd.get(), asSockaddr(local), sizeof local) != 0) fail(what + ": bind", errno);
  if (::listen(fd.get(), 4) != 0) fail(what + ": listen", errno);
  return fd;
}

FileDescriptor connectTcp(const sockaddr_in& remote, hal::Nanoseconds timeout) {
  const std::string what = "TCP connect to " + toString(remote);
  FileDescriptor fd = openSocket(SOCK_STREAM, what);
  const int on = 1;
  ::setsockopt(fd.get(), IPPROTO_TCP, TCP_NODELAY, &on, sizeof on);
  if (::connect(fd.get(), asSockaddr(remote), sizeof remote) != 0) {
    if (errno != EINPROGRESS) fail(what, errno);
    pollfd p{fd.get(), POLLOUT, 0};
    const int ready = ::poll(&p, 1, pollTimeoutMs(timeout));
    if (ready == 0) throw std::runtime_error(what + ": no answer within the timeout");
    if (ready < 0) fail(what, errno);
    int error = 0;
    socklen_t size = sizeof error;
    ::getsockopt(fd.get(), SOL_SOCKET, SO_ERROR, &error, &size);
    if (error != 0) fail(what, error);
  }
  return fd;
}

std::uint16_t localPort(int fd) {
  sockaddr_in a{};
  socklen_t size = sizeof a;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &size) != 0) fail("getsockname", errno);
  return ntohs(a.sin_port);
}

bool waitReadable(int fd, hal::Nanoseconds timeout) {
  // ppoll, not poll: poll's whole milliseconds would round a 1.5 ms wait up to 2.
  pollfd p{fd, POLLIN, 0};
  const hal::Nanoseconds wait = std::max<hal::Nanoseconds>(timeout, 0);
  const timespec t{static_cast<time_t>(wait / hal::kSecond), static_cast<long>(wait % hal::kSecond)};
  return ::ppoll(&p, 1, &t, nullptr) > 0;
}

void readExact(int fd, wire::Bytes out, hal::Nanoseconds timeout, const char* what) {
  const hal::Nanoseconds deadline = hal::monotonicNow() + timeout;
  std::size_t done = 0;
  while (done < out.size()) {  // bounded by the deadline
    const long n = ::recv(fd, out.data() + done, out.size() - done, 0);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n == 0) throw std::runtime_error(std::string(what) + ": the peer closed the connection");
    if (errno != EAGAIN && errno != EINTR) fail(what, errno);
    const hal::Nanoseconds remaining = deadline - hal::monotonicNow();
    if (remaining <= 0 || !waitReadable(fd, remaining)) {
      throw std::runtime_error(std::string(what) + ": no answer within the timeout");
    }
  }
}

void writeAll(int fd, wire::ConstBytes data, hal::Nanoseconds timeout, const char* what) {
  const hal::Nanoseconds deadline = hal::monotonicNow() + timeout;
  std::size_t done = 0;
  while (done < data.size()) {  // bounded by the deadline
    const long n = ::send(fd, data.data() + done, data.size() - done, MSG_NOSIGNAL);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EINTR) fail(what, errno);
    pollfd p{fd, POLLOUT, 0};
    if (hal::monotonicNow() >= deadline || ::poll(&p, 1, pollTimeoutMs(deadline - hal::monotonicNow())) <= 0) {
      throw std::runtime_error(std::string(what) + ": could not send within the timeout");
    }
  }
}

long receiveDatagram(int fd, wire::Bytes buffer, sockaddr_in* from) {
  socklen_t size = sizeof(sockaddr_in);
  const long n = ::recvfrom(fd, buffer.data(), buffer.size(), MSG_DONTWAIT,
                            reinterpret_cast<sockaddr*>(from), from ? &size : nullptr);
  if (n >= 0) return n;
  return errno == EWOULDBLOCK ? -EAGAIN : -errno;
}

bool enableArrivalStamps(int fd) {
  const int on = 1;
  return ::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) == 0;
}

long receiveStampedDatagram(int fd, wire::Bytes buffer, hal::Nanoseconds& arrival, sockaddr_in* from) {
  iovec data{buffer.data(), buffer.size()};
  alignas(cmsghdr) unsigned char control[CMSG_SPACE(sizeof(timespec))];
  msghdr message{};
  message.msg_name = from;
  message.msg_namelen = from != nullptr ? sizeof *from : 0;
  message.msg_iov = &data;
  message.msg_iovlen = 1;
  message.msg_control = control;
  message.msg_controllen = sizeof control;
  const long n = ::recvmsg(fd, &message, MSG_DONTWAIT);
  if (n < 0) return errno == EWOULDBLOCK ? -EAGAIN : -errno;
  arrival = 0;
  for (cmsghdr* c = CMSG_FIRSTHDR(&message); c != nullptr; c = CMSG_NXTHDR(&message, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
      timespec t;
      std::memcpy(&t, CMSG_DATA(c), sizeof t);  // CMSG_DATA need not be aligned for timespec
      arrival = hal::Nanoseconds(t.tv_sec) * hal::kSecond + t.tv_nsec;
    }
  }
  return n;
}

hal::Nanoseconds realtimeNow() {
  timespec t;
  ::clock_gettime(CLOCK_REALTIME, &t);
  return hal::Nanoseconds(t.tv_sec) * hal::kSecond + t.tv_nsec;
}

int sendDatagram(int fd, wire::ConstBytes data, const sockaddr_in& to) {
  const long n = ::sendto(fd, data.data(), data.size(), MSG_DONTWAIT | MSG_NOSIGNAL, asSockaddr(to), sizeof to);
  return n == static_cast<long>(data.size()) ? 0 : (n < 0 ? -errno : -EMSGSIZE);
}

}  // namespace teleloco::net
