// `teleloco relay` run as a child process: bad options are refused with a message naming the
// option; a run on loopback relays datagrams both ways, stops at SIGTERM and prints its counters.

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "tests/firmware/run_program.h"

extern char** environ;

namespace teleloco::test {
namespace {

using SteadyClock = std::chrono::steady_clock;

sockaddr_in loopback(std::uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

/// A UDP socket on 127.0.0.1 at an ephemeral port, non-blocking.
class Socket {
 public:
  Socket() : fd_(::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0)) {
    if (fd_ < 0) throw std::runtime_error("socket() failed");
    sockaddr_in local = loopback(0);
    socklen_t size = sizeof local;
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0 ||
        ::getsockname(fd_, reinterpret_cast<sockaddr*>(&local), &size) != 0) {
      ::close(fd_);
      throw std::runtime_error("bind() failed");
    }
    port_ = ntohs(local.sin_port);
  }
  ~Socket() { ::close(fd_); }
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;

  std::uint16_t port() const { return port_; }
  void send(std::uint16_t port, std::uint32_t seq) const {
    const sockaddr_in to = loopback(port);
    (void)::sendto(fd_, &seq, sizeof seq, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  }
  /// Datagrams that arrive within `wait`.
  int receive(std::chrono::milliseconds wait) const {
    int got = 0;
    const auto end = SteadyClock::now() + wait;
    for (;;) {
      std::array<std::uint8_t, 64> buffer{};
      while (::recv(fd_, buffer.data(), buffer.size(), 0) >= 0) ++got;
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - SteadyClock::now()).count();
      if (left <= 0) return got;
      pollfd p{fd_, POLLIN, 0};
      (void)::poll(&p, 1, static_cast<int>(left));
    }
  }

 private:
  int fd_;
  std::uint16_t port_ = 0;
};

/// A free UDP port on 127.0.0.1 right now (bound, then closed: the relay takes it a moment later).
std::uint16_t freePort() { return Socket().port(); }

std::vector<std::string> withPorts(std::uint16_t port_a, std::uint16_t target_a, std::uint16_t port_b,
                                   std::uint16_t target_b, const std::vector<std::string>& more) {
  std::vector<std::string> args = {"relay",      "--port-a",   std::to_string(port_a), "--target-a",
                                   std::to_string(target_a), "--port-b", std::to_string(port_b),
                                   "--target-b", std::to_string(target_b)};
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

TEST(RelayCommand, RefusesBadOptionsNamingThem) {
  struct Case {
    std::vector<std::string> args;
    int exit_code;  ///< -1: any non-zero
    std::string fragment;
  };
  const std::string a = std::to_string(freePort());
  const std::string b = std::to_string(freePort());
  const std::vector<std::string> ports = {"--port-a", a, "--target-a", "47901", "--port-b", b, "--target-b", "47902"};
  const auto with = [&](std::vector<std::string> more) {
    std::vector<std::string> args = {"relay"};
    args.insert(args.end(), ports.begin(), ports.end());
    args.insert(args.end(), more.begin(), more.end());
    args.insert(args.end(), {"--duration", "0.1"});
    return args;
  };
  const Socket taken;
  const std::vector<Case> cases = {
      {{"relay", "--port-a", a, "--target-a", "47901", "--port-b", b, "--duration", "0.1"}, -1, "--target-b"},
      {with({"--ab-loss", "150"}), -1, "--ab-loss"},
      {with({"--ba-duplicate", "-1"}), -1, "--ba-duplicate"},
      {with({"--ab-burst-length", "0"}), -1, "--ab-burst-length"},
      {with({"--ba-delay", "20000"}), -1, "--ba-delay"},
      {with({"--ab-jitter", "fast"}), -1, "--ab-jitter"},
      {with({"--address", "localhost"}), -1, "--address"},
      {with({"--bogus", "1"}), -1, "--bogus"},
      {with({"--address", "192.168.1.10"}), 1,
       "teleloco relay: --address: must be in 127.0.0.0/8 (loopback) or 10.0.0.0/8 (test namespaces) only (got "
       "\"192.168.1.10\")"},
      {with({"--address-b", "8.8.8.8"}), 1, "teleloco relay: --address-b: must be in 127.0.0.0/8"},
      {with({"--target-address-b", "172.16.0.1"}), 1, "teleloco relay: --target-address-b: must be in 127.0.0.0/8"},
      {{"relay", "--port-a", a, "--target-a", "47901", "--port-b", b, "--target-b", a, "--duration", "0.1"}, 1,
       "teleloco relay: --target-b: is one of the relay's own ports"},
      {{"relay", "--port-a", std::to_string(taken.port()), "--target-a", "47901", "--port-b", b, "--target-b",
        "47902", "--duration", "0.1"},
       3, "socket A"},
  };
  for (const Case& c : cases) {
    const ProgramResult r = runTeleloco(c.args);
    std::string line;
    for (const std::string& arg : c.args) line += arg + " ";
    if (c.exit_code < 0) {
      EXPECT_NE(r.exit_code, 0) << line;
    } else {
      EXPECT_EQ(r.exit_code, c.exit_code) << line << "\n" << r.err;
    }
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << line << "\nexpected: " << c.fragment << "\n     got: " << r.err;
    EXPECT_EQ(r.out.find("a_to_b"), std::string::npos) << "no counters: it never ran\n" << line;
  }
}

TEST(RelayCommand, EndsAfterItsDurationWithItsCounters) {
  const ProgramResult r = runTeleloco(withPorts(freePort(), 47901, freePort(), 47902, {"--duration", "0.3"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["a_to_b"]["received"], 0);
  EXPECT_EQ(j["b_to_a"]["received"], 0);
  EXPECT_GE(j["seconds"].get<double>(), 0.3);
  EXPECT_NE(r.err.find("teleloco relay: A→B: received 0"), std::string::npos) << r.err;
}

/// The relay as a child process, its stdout and stderr in files, stopped by a signal.
class RelayProcess {
 public:
  explicit RelayProcess(const std::vector<std::string>& args) {
    out_ = temporaryFile();
    err_ = temporaryFile();
    std::vector<std::string> text = test::telelocoCommand(args);
    std::vector<char*> argv;
    for (std::string& arg : text) argv.push_back(arg.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, out_, STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, err_, STDERR_FILENO);
    if (posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~RelayProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      (void)waitFor();
    }
    ::close(out_);
    ::close(err_);
  }
  RelayProcess(const RelayProcess&) = delete;
  RelayProcess& operator=(const RelayProcess&) = delete;

  bool running() const { return pid_ > 0; }
  /// SIGTERM, then its exit code (-1 if it did not exit normally).
  int terminate() {
    ::kill(pid_, SIGTERM);
    const int code = waitFor();
    pid_ = -1;
    return code;
  }
  std::string out() const { return readAll(out_); }
  std::string err() const { return readAll(err_); }

 private:
  static int temporaryFile() {
    const char* dir = std::getenv("TMPDIR");
    std::string name = std::string(dir != nullptr ? dir : "/tmp") + "/teleloco_relay_XXXXXX";
    const int fd = mkostemp(name.data(), O_CLOEXEC);
    if (fd < 0) throw std::runtime_error("cannot create a temporary file");
    unlink(name.c_str());
    return fd;
  }
  static std::string readAll(int fd) {
    std::string text;
    lseek(fd, 0, SEEK_SET);
    char buffer[4096];
    ssize_t got = 0;
    while ((got = read(fd, buffer, sizeof buffer)) > 0) text.append(buffer, static_cast<std::size_t>(got));
    return text;
  }
  int waitFor() const {
    int status = 0;
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  pid_t pid_ = -1;
  int out_ = -1;
  int err_ = -1;
};

TEST(RelayCommand, RelaysBothWaysOnLoopbackUntilSigterm) {
  const Socket a;  // side A's program
  const Socket b;  // side B's program
  const std::uint16_t port_a = freePort();
  const std::uint16_t port_b = freePort();
  RelayProcess relay(withPorts(port_a, a.port(), port_b, b.port(),
                               {"--address", "127.0.0.1", "--target-address-b", "127.0.0.1", "--ba-duplicate", "100",
                                "--ab-delay", "2", "--ab-jitter", "1", "--seed", "3"}));
  ASSERT_TRUE(relay.running());
  // Until the relay is up (bounded): a datagram every 20 ms.
  int warm_up_received = 0;
  const auto give_up = SteadyClock::now() + std::chrono::seconds(10);
  std::uint32_t seq = 0;
  while (warm_up_received == 0 && SteadyClock::now() < give_up) {
    a.send(port_a, seq++);
    warm_up_received = b.receive(std::chrono::milliseconds(20));
  }
  ASSERT_GT(warm_up_received, 0) << "the relay never forwarded a datagram\n" << relay.err();
  constexpr int kCount = 100;
  int at_b = warm_up_received;
  int at_a = 0;
  for (int k = 0; k < kCount; k += 10) {  // in batches, so that no socket buffer overflows
    for (int i = 0; i < 10; ++i) {
      a.send(port_a, seq++);
      b.send(port_b, seq++);
    }
    at_b += b.receive(std::chrono::milliseconds(30));
    at_a += a.receive(std::chrono::milliseconds(1));
  }
  at_b += b.receive(std::chrono::milliseconds(200));
  at_a += a.receive(std::chrono::milliseconds(200));
  ASSERT_EQ(relay.terminate(), 0) << relay.err();

  const std::string out = relay.out();
  const nlohmann::json j = nlohmann::json::parse(out);
  const nlohmann::json& ab = j["a_to_b"];
  const nlohmann::json& ba = j["b_to_a"];
  EXPECT_GE(ab["received"].get<int>(), kCount + 1);  // the warm-up's that reached it as well
  EXPECT_EQ(ab["forwarded"].get<int>(), at_b);
  EXPECT_EQ(ab["forwarded"], ab["received"]);
  EXPECT_EQ(ba["received"].get<int>(), kCount);
  EXPECT_EQ(ba["forwarded"].get<int>(), kCount);
  EXPECT_EQ(ba["duplicated"].get<int>(), kCount) << "--ba-duplicate 100: every one twice";
  EXPECT_EQ(at_a, 2 * kCount);
  for (const nlohmann::json* d : {&ab, &ba}) {
    EXPECT_EQ((*d)["dropped_random"], 0);
    EXPECT_EQ((*d)["send_failed"], 0);
    EXPECT_EQ((*d)["pending_at_stop"], 0);
  }
  EXPECT_EQ(j["seed"], 3);
  const std::string err = relay.err();
  EXPECT_NE(err.find("teleloco relay: A→B: received"), std::string::npos) << err;
  EXPECT_NE(err.find("teleloco relay: B→A: received " + std::to_string(kCount)), std::string::npos) << err;
  EXPECT_NE(err.find("stopped by a signal"), std::string::npos) << err;
}

}  // namespace
}  // namespace teleloco::test
