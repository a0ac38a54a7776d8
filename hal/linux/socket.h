#pragma once
/// @file socket.h
/// The few socket operations the UDP/TCP drivers and their emulated peers share. Set-up
/// functions (open, bind, connect, accept, exact reads with a deadline) may be slow and throw
/// std::runtime_error naming the operation, the address and the cause; the per-tick functions
/// (receiveDatagram, sendDatagram) never block, never throw and never allocate.

#include <netinet/in.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "hal/linux/wire_bytes.h"
#include "hal/time.h"

namespace teleloco::net {

/// Owns one file descriptor.
class FileDescriptor {
 public:
  FileDescriptor() = default;
  explicit FileDescriptor(int fd) : fd_(fd) {}
  FileDescriptor(FileDescriptor&& other) noexcept : fd_(other.release()) {}
  FileDescriptor& operator=(FileDescriptor&& other) noexcept;
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  ~FileDescriptor() { reset(); }

  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  int release();
  void reset();

 private:
  int fd_ = -1;
};

/// IPv4 address and port; throws if address is not a dotted quad.
sockaddr_in endpoint(const std::string& address, std::uint16_t port);
std::string toString(const sockaddr_in& endpoint);

/// A non-blocking UDP socket bound to local (port 0: an ephemeral one).
FileDescriptor openUdp(const sockaddr_in& local);
/// A non-blocking TCP socket listening on local.
FileDescriptor listenTcp(const sockaddr_in& local);
/// Connects within timeout; the socket returned is non-blocking with TCP_NODELAY.
FileDescriptor connectTcp(const sockaddr_in& remote, hal::Nanoseconds timeout);
/// The port a socket is bound to.
std::uint16_t localPort(int fd);

/// Waits until fd is readable or timeout passes; false on timeout.
bool waitReadable(int fd, hal::Nanoseconds timeout);
/// Reads exactly out.size() bytes from a stream within timeout; throws on timeout, error or
/// end of stream.
void readExact(int fd, wire::Bytes out, hal::Nanoseconds timeout, const char* what);
/// Writes all of data to a stream within timeout; throws on timeout or error.
void writeAll(int fd, wire::ConstBytes data, hal::Nanoseconds timeout, const char* what);

/// One datagram into buffer, non-blocking. Returns the bytes it put there (≥ 0): a datagram longer
/// than the buffer is cut to buffer.size(), so a receiver gives a buffer one byte longer than its
/// longest message and its decoder judges a cut one like any other (its header, else long).
/// −EAGAIN if none is pending, −errno on error.
long receiveDatagram(int fd, wire::Bytes buffer, sockaddr_in* from = nullptr);
/// Asks the kernel to stamp every datagram of a UDP socket on arrival (SO_TIMESTAMPNS). False if
/// it offers none (qemu-user does not): the datagrams then arrive unstamped (arrival 0).
bool enableArrivalStamps(int fd);
/// receiveDatagram for a socket with arrival stamps: also the kernel's arrival time of the
/// datagram [ns, CLOCK_REALTIME] in `arrival` (0 if it gave none), and its sender in `from`.
/// One recvmsg, no allocation.
long receiveStampedDatagram(int fd, wire::Bytes buffer, hal::Nanoseconds& arrival, sockaddr_in* from = nullptr);
/// Whether a datagram's sender is the configured peer: the same IPv4 address and port.
inline bool sameEndpoint(const sockaddr_in& a, const sockaddr_in& b) {
  return a.sin_family == b.sin_family && a.sin_addr.s_addr == b.sin_addr.s_addr && a.sin_port == b.sin_port;
}
/// CLOCK_REALTIME now [ns]: the clock of the arrival stamps.
hal::Nanoseconds realtimeNow();

/// Sends one datagram, non-blocking. 0 on success, −errno (EAGAIN, ENOBUFS, …) otherwise.
int sendDatagram(int fd, wire::ConstBytes data, const sockaddr_in& to);

}  // namespace teleloco::net
