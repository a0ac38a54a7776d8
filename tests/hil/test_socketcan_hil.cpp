// can::SocketCanTransport on a real kernel socket: vcan0 in the hardware-in-the-loop guest
// (toolchain/hil/guest.sh), or on any machine where vcan0 is up. vcan hands every frame to the
// other sockets bound to the interface, so two transports on vcan0 are two nodes of one bus.
// Also checks the guest's other facilities later tests rely on (uinput, evdev, netem, veth).
// Every test skips with the reason where the kernel has no CAN (and fails in the guest); guest
// time is unreliable, so time bounds are loose and only guard against hangs.

#include "hal/linux/socketcan.h"

#include <fcntl.h>
#include <linux/can.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace teleloco::test {
namespace {

using can::Frame;
using can::SendResult;
using can::SocketCanTransport;
using Clock = std::chrono::steady_clock;

constexpr const char* kInterface = "vcan0";
constexpr std::chrono::seconds kLooseTimeout{5};  // a frame on vcan takes microseconds

/// Why SocketCAN on vcan0 cannot be used here, or "" if it can.
std::string canUnavailable() {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    return std::string("no CAN in this kernel (socket(AF_CAN): ") + std::strerror(errno) +
           "); run the hil tests in the guest: bash toolchain/hil/run_hil_tests.sh";
  }
  ::close(fd);
  if (::if_nametoindex(kInterface) == 0) {
    return "no vcan0: modprobe vcan; ip link add dev vcan0 type vcan; ip link set up vcan0";
  }
  return {};
}

/// Skips where SocketCAN is missing, except in the guest (guest.sh sets HIL_GUEST), which
/// exists to have it: there a missing facility fails.
class SocketCanHil : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string why = canUnavailable();
    if (why.empty()) return;
    if (std::getenv("HIL_GUEST") != nullptr) FAIL() << "in the HIL guest: " << why;
    GTEST_SKIP() << why;
  }
};

/// Polls until a data frame arrives or the loose timeout passes.
bool receiveWithin(SocketCanTransport& t, Frame& frame) {
  const auto deadline = Clock::now() + kLooseTimeout;
  while (!t.receive(frame)) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) return false;
    pollfd p{t.fd(), POLLIN, 0};
    ::poll(&p, 1, static_cast<int>(left.count()) + 1);
  }
  return true;
}

/// Drains everything pending; returns how many data frames that was.
long drain(SocketCanTransport& t) {
  long n = 0;
  Frame f;
  while (t.receive(f)) ++n;
  return n;
}

std::vector<Frame> sampleFrames(std::uint32_t id_base) {
  std::vector<Frame> frames;
  for (std::uint8_t dlc = 0; dlc <= 8; ++dlc) {
    Frame f;
    f.id = (id_base + dlc * 0x91u) & 0x7FFu;
    f.dlc = dlc;
    for (std::uint8_t i = 0; i < dlc; ++i)
      f.data[i] = static_cast<std::uint8_t>(0xA5u ^ (dlc * 16u + i));
    frames.push_back(f);
  }
  frames.front().id = 0x000;  // NMT, the lowest identifier
  frames.back().id = 0x7FF;   // the highest 11-bit identifier
  return frames;
}

void expectSameFrame(const Frame& sent, const Frame& got) {
  EXPECT_EQ(got.id, sent.id);
  ASSERT_EQ(got.dlc, sent.dlc) << "id 0x" << std::hex << sent.id;
  for (int i = 0; i < sent.dlc; ++i) EXPECT_EQ(got.data[i], sent.data[i]) << "byte " << i;
}

/// Runs a shell command; its standard output, and its exit status in status.
std::string run(const std::string& command, int& status) {
  std::string out;
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (p == nullptr) {
    status = -1;
    return out;
  }
  std::array<char, 256> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), p) != nullptr) out += buffer.data();
  status = ::pclose(p);
  return out;
}

bool exists(const char* path) {
  struct stat s {};
  return ::stat(path, &s) == 0;
}

TEST_F(SocketCanHil, FramesCrossBothWaysIntact) {
  SocketCanTransport a(kInterface);
  SocketCanTransport b(kInterface);
  drain(a);
  drain(b);
  for (const auto& [from, to, base] : {std::tuple{&a, &b, 0x100u}, std::tuple{&b, &a, 0x580u}}) {
    const std::vector<Frame> frames = sampleFrames(base);
    for (const Frame& f : frames) ASSERT_EQ(from->send(f), SendResult::kOk);
    for (const Frame& f : frames) {  // one socket, one interface: the kernel keeps the order
      Frame got;
      ASSERT_TRUE(receiveWithin(*to, got)) << "frame 0x" << std::hex << f.id << " never arrived";
      expectSameFrame(f, got);
    }
    Frame extra;
    EXPECT_FALSE(to->receive(extra)) << "a frame more than was sent";
    // CAN_RAW_RECV_OWN_MSGS is off: a node does not read back its own frames.
    EXPECT_FALSE(from->receive(extra))
        << "the sender received its own frame 0x" << std::hex << extra.id;
  }
  EXPECT_EQ(a.status().error_frames, 0u);
  EXPECT_EQ(b.status().error_frames, 0u);
  EXPECT_FALSE(a.status().bus_off);
}

TEST_F(SocketCanHil, ReceiveReturnsFalseAtOnceWhenNothingIsPending) {
  SocketCanTransport t(kInterface);
  drain(t);
  const int flags = ::fcntl(t.fd(), F_GETFL);
  EXPECT_NE(flags & O_NONBLOCK, 0) << "the socket is blocking";
  const auto start = Clock::now();
  Frame f;
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(t.receive(f));
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(1))
      << "100 empty receives took long: blocking?";
}

TEST(SocketCanHilOpen, UnknownInterfaceThrowsNamingIt) {
  const int probe = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  const bool have_can = probe >= 0;
  if (have_can) ::close(probe);
  try {
    SocketCanTransport t("nosuchcan7");
    FAIL() << "opened an interface that does not exist";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("nosuchcan7"), std::string::npos) << what;
    // Without CAN in the kernel the socket itself fails first; with it, the interface look-up.
    EXPECT_NE(what.find(have_can ? "find the interface" : "socket(AF_CAN)"), std::string::npos)
        << what;
  }
  EXPECT_THROW(SocketCanTransport("a_name_of_16char"), std::runtime_error);
  EXPECT_THROW(SocketCanTransport(""), std::runtime_error);
}

TEST_F(SocketCanHil, FloodUntilTheKernelRefusesOrOneHundredThousandFrames) {
  constexpr long kMaxFrames = 100'000;
  SocketCanTransport sender(kInterface);
  SocketCanTransport receiver(kInterface);  // never read during the flood: its queue overflows
  drain(receiver);
  Frame f;
  f.id = 0x181;
  f.dlc = 8;
  long ok = 0;
  long first_full = -1;
  long full = 0;
  long errors = 0;
  const auto start = Clock::now();
  for (long i = 0; i < kMaxFrames; ++i) {
    f.data[0] = static_cast<std::uint8_t>(i);
    const SendResult r = sender.send(f);
    if (r == SendResult::kOk) {
      ++ok;
    } else if (r == SendResult::kQueueFull) {
      ++full;
      if (first_full < 0) first_full = i;
      if (full >= 1000) break;  // the queue stays full while nobody drains it
    } else {
      ++errors;
      break;
    }
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  const long queued = drain(receiver);
  // The frames the idle receiver's full queue dropped are not in status().rx_overflow, which
  // counts only what the controller reports in error frames: printed, not asserted.
  std::printf(
      "flood on %s: %ld sent, %ld kQueueFull (first at frame %ld), %ld kError in %.2f s "
      "(%.0f frames/s); the idle receiver held %ld of them, its rx_overflow reads %llu\n",
      kInterface, ok, full, first_full, errors, seconds, static_cast<double>(ok) / seconds, queued,
      static_cast<unsigned long long>(receiver.status().rx_overflow));
  EXPECT_EQ(errors, 0) << "send reported kError, not kQueueFull";
  EXPECT_GT(ok, 0);
  EXPECT_GT(queued, 0);
  // After the flood both ends still work.
  Frame marker;
  marker.id = 0x701;
  marker.dlc = 1;
  marker.data[0] = 0x05;
  const auto deadline = Clock::now() + kLooseTimeout;
  SendResult r = sender.send(marker);
  while (r == SendResult::kQueueFull && Clock::now() < deadline) r = sender.send(marker);
  ASSERT_EQ(r, SendResult::kOk);
  Frame got;
  ASSERT_TRUE(receiveWithin(receiver, got));
  expectSameFrame(marker, got);
}

TEST_F(SocketCanHil, SendOnAnInterfaceThatIsDownIsAnErrorAndRecovers) {
  if (std::getenv("HIL_GUEST") == nullptr)
    GTEST_SKIP() << "takes vcan0 down: runs only in the HIL guest";
  SocketCanTransport a(kInterface);
  SocketCanTransport b(kInterface);
  drain(b);
  int status = 0;
  const std::string down = run("ip link set down dev vcan0", status);
  ASSERT_EQ(status, 0) << down;
  Frame f;
  f.id = 0x201;
  f.dlc = 2;
  f.data = {0x12, 0x34};
  const SendResult while_down = a.send(f);
  const std::string up = run("ip link set up dev vcan0", status);
  ASSERT_EQ(status, 0) << up;
  EXPECT_EQ(while_down, SendResult::kError) << "ENETDOWN is not a full queue";
  ASSERT_EQ(a.send(f), SendResult::kOk);  // the same socket works again once the link is up
  Frame got;
  ASSERT_TRUE(receiveWithin(b, got));
  expectSameFrame(f, got);
}

TEST_F(SocketCanHil, CandumpAndCansendAgreeWithTheTransport) {
  int status = 0;
  run("command -v candump && command -v cansend", status);
  if (status != 0) GTEST_SKIP() << "can-utils is not installed (toolchain/setup.sh installs it)";
  SocketCanTransport t(kInterface);
  drain(t);
  // candump -L prints "(time) vcan0 123#0102AABB"; keep sending until it has bound and caught one.
  FILE* dump = ::popen("timeout 20 candump -L -n 1 vcan0", "r");
  ASSERT_NE(dump, nullptr);
  Frame f;
  f.id = 0x123;
  f.dlc = 4;
  f.data = {0x01, 0x02, 0xAA, 0xBB};
  pollfd p{::fileno(dump), POLLIN, 0};
  for (int i = 0; i < 400 && ::poll(&p, 1, 0) == 0; ++i) {
    ASSERT_EQ(t.send(f), SendResult::kOk);
    ::poll(&p, 1, 50);
  }
  std::array<char, 256> line{};
  const bool got_line = std::fgets(line.data(), line.size(), dump) != nullptr;
  ::pclose(dump);
  ASSERT_TRUE(got_line) << "candump printed nothing";
  EXPECT_NE(std::string(line.data()).find("vcan0 123#0102AABB"), std::string::npos) << line.data();

  drain(t);
  run("cansend vcan0 7FF#DEADBEEF00", status);
  ASSERT_EQ(status, 0);
  Frame got;
  ASSERT_TRUE(receiveWithin(t, got));
  Frame expected;
  expected.id = 0x7FF;
  expected.dlc = 5;
  expected.data = {0xDE, 0xAD, 0xBE, 0xEF, 0x00};
  expectSameFrame(expected, got);
}

// What later HIL tests rely on: a fake input device through uinput, read back through evdev;
// delay and loss with netem; veth pairs. Done in a private network namespace, so that nothing
// stays behind on the guest's own interfaces.
TEST_F(SocketCanHil, GuestHasUinputEvdevNetemAndVeth) {
  EXPECT_TRUE(exists("/sys/module/uinput") || exists("/dev/uinput")) << "no uinput";
  EXPECT_TRUE(exists("/sys/module/evdev") || exists("/sys/class/input")) << "no evdev";
  if (::geteuid() != 0) GTEST_SKIP() << "netem and veth need root (the guest runs as root)";
  int status = 0;
  const std::string netem = run(
      "unshare --net sh -c 'ip link set up dev lo && tc qdisc add dev lo root netem delay 1ms && "
      "tc qdisc show dev lo'",
      status);
  EXPECT_EQ(status, 0) << netem;
  EXPECT_NE(netem.find("netem"), std::string::npos) << netem;
  EXPECT_NE(netem.find("delay 1ms"), std::string::npos) << netem;
  const std::string veth =
      run("unshare --net sh -c 'ip link add hil0 type veth peer name hil1 && ip link show hil1'",
          status);
  EXPECT_EQ(status, 0) << veth;
  EXPECT_NE(veth.find("hil1@hil0"), std::string::npos) << veth;
}

}  // namespace
}  // namespace teleloco::test
