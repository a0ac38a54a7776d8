// The real-time set-up: what it finds missing on a machine and how it says so (on machines the
// test describes), what it reads off this one (against /proc, read independently), and what
// enterRealtime() does to a process (in a forked child, so the test runner keeps its own
// scheduling and memory).
#include <gtest/gtest.h>

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/utsname.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

#include "hal/linux/realtime_setup.h"
#include "tests/support/emulation.h"

namespace teleloco::hal {
namespace {

RealtimeGrants grantedMachine() {
  RealtimeGrants g;
  g.kernel = "6.1.0-28-rt-amd64";
  g.preempt_rt = true;
  g.rtprio_limit = 99;
  g.memlock_limit = UINT64_MAX;
  g.cpus = 4;
  g.allowed_cpus = {0, 1, 2, 3};
  return g;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(RealtimeSetup, AGrantedMachineMissesNothing) {
  RealtimeSettings s;
  s.cpu = 3;
  EXPECT_TRUE(missingRealtime(s, grantedMachine()).empty());
  EXPECT_TRUE(checkRealtime(s, grantedMachine()).empty());
}

TEST(RealtimeSetup, EachMissingItemSaysWhatAndHowToGrantIt) {
  RealtimeSettings s;
  s.priority = 90;
  s.cpu = 5;
  RealtimeGrants g = grantedMachine();
  g.kernel = "6.1.0-28-amd64";
  g.preempt_rt = false;
  g.rtprio_limit = 0;
  g.memlock_limit = 8 * 1024 * 1024;
  const std::vector<std::string> missing = missingRealtime(s, g);
  ASSERT_EQ(missing.size(), 4u);
  EXPECT_TRUE(contains(missing[0], "the kernel 6.1.0-28-amd64 is not PREEMPT_RT")) << missing[0];
  EXPECT_TRUE(contains(missing[0], "linux-image-rt-amd64")) << missing[0];
  EXPECT_TRUE(contains(missing[1], "SCHED_FIFO at priority 90 is not permitted (RLIMIT_RTPRIO is 0")) << missing[1];
  EXPECT_TRUE(contains(missing[1], "LimitRTPRIO=90")) << missing[1];
  EXPECT_TRUE(contains(missing[1], "rtprio 99")) << missing[1];
  EXPECT_TRUE(contains(missing[2], "limited to 8192 KiB (RLIMIT_MEMLOCK)")) << missing[2];
  EXPECT_TRUE(contains(missing[2], "LimitMEMLOCK=infinity")) << missing[2];
  EXPECT_TRUE(contains(missing[3], "CPU 5 is not one this process may run on (allowed: 0,1,2,3)")) << missing[3];
}

TEST(RealtimeSetup, CapabilitiesGrantWhatTheLimitsWithhold) {
  RealtimeGrants g = grantedMachine();
  g.rtprio_limit = 0;
  g.memlock_limit = 64 * 1024;
  g.cap_sys_nice = true;
  g.cap_ipc_lock = true;
  EXPECT_TRUE(missingRealtime(RealtimeSettings{}, g).empty());
  g.rtprio_limit = 50;  // below the priority asked for
  g.cap_sys_nice = false;
  EXPECT_EQ(missingRealtime(RealtimeSettings{}, g).size(), 1u);
}

TEST(RealtimeSetup, RequiredRefusesNamingEveryItemAndBestEffortGoesOn) {
  RealtimeGrants g = grantedMachine();
  g.preempt_rt = false;
  g.rtprio_limit = 0;
  RealtimeSettings s;
  try {
    checkRealtime(s, g);
    FAIL() << "a required set-up on a machine without it must refuse";
  } catch (const std::runtime_error& e) {
    const std::string text = e.what();
    EXPECT_TRUE(contains(text, "not real-time:")) << text;
    EXPECT_TRUE(contains(text, "PREEMPT_RT")) << text;
    EXPECT_TRUE(contains(text, "SCHED_FIFO")) << text;
    EXPECT_TRUE(contains(text, "realtime.policy: best-effort")) << text;
  }
  s.policy = RealtimePolicy::kBestEffort;
  EXPECT_EQ(checkRealtime(s, g).size(), 2u);
}

TEST(RealtimeSetup, SettingsOutOfRangeAreNamed) {
  RealtimeSettings s;
  s.priority = 0;
  EXPECT_THROW(validate(s), std::invalid_argument);
  s.priority = 80;
  s.cpu = -2;
  EXPECT_THROW(validate(s), std::invalid_argument);
  s.cpu = -1;
  EXPECT_NO_THROW(validate(s));
}

/// The value after "<key>:" in /proc/self/status.
std::string procStatus(const std::string& key) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind(key + ":", 0) == 0) {
      std::string value = line.substr(key.size() + 1);
      return value.substr(value.find_first_not_of(" \t"));
    }
  }
  return "";
}

TEST(RealtimeSetup, WhatItReadsOffThisMachineIsWhatProcShows) {
  const RealtimeGrants g = readRealtimeGrants();
  utsname name{};
  ASSERT_EQ(::uname(&name), 0);
  EXPECT_EQ(g.kernel, name.release);
  std::ifstream realtime("/sys/kernel/realtime");
  std::string flag;
  realtime >> flag;
  EXPECT_EQ(g.preempt_rt, flag == "1");
  // /proc/self/limits: "Max realtime priority     0      0      "
  std::ifstream limits("/proc/self/limits");
  std::string line;
  while (std::getline(limits, line)) {
    std::istringstream fields(line.substr(26));
    std::string soft;
    fields >> soft;
    if (line.rfind("Max realtime priority", 0) == 0) {
      EXPECT_EQ(g.rtprio_limit, soft == "unlimited" ? UINT64_MAX : std::stoull(soft));
    }
    if (line.rfind("Max locked memory", 0) == 0) {
      EXPECT_EQ(g.memlock_limit, soft == "unlimited" ? UINT64_MAX : std::stoull(soft));
    }
  }
  const std::uint64_t caps = std::stoull(procStatus("CapEff"), nullptr, 16);
  EXPECT_EQ(g.cap_sys_nice, ((caps >> 23) & 1U) == 1U);
  EXPECT_EQ(g.cap_ipc_lock, ((caps >> 14) & 1U) == 1U);
  EXPECT_EQ(g.cpus, static_cast<int>(std::thread::hardware_concurrency()));  // sched_getaffinity's count
}

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define TELELOCO_SHADOW_MEMORY 1  // mlockall would lock the sanitizer's terabytes of shadow
#endif

/// Runs enterRealtime in a child process; the child checks each claim of the report against the
/// kernel's view of itself and exits with a bit per claim that does not hold.
int enterRealtimeInAChild(const RealtimeSettings& s) {
  const pid_t child = ::fork();
  if (child == 0) {
    std::atomic<bool> stop{false};
    std::atomic<pid_t> other_tid{0};
    std::thread other([&] {
      other_tid = ::gettid();
      while (!stop) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    });
    while (other_tid == 0) std::this_thread::yield();
    int bad = 0;
    try {
      const RealtimeReport r = enterRealtime(s, "tl-test-control");
      const bool locked = std::stol(procStatus("VmLck")) > 0;  // "VmLck:     65536 kB"
      if (r.memory_locked != locked) bad |= 1;
      if (r.fifo != (::sched_getscheduler(0) == SCHED_FIFO)) bad |= 2;
      cpu_set_t mine;
      ::sched_getaffinity(0, sizeof mine, &mine);
      if (r.pinned != (s.cpu >= 0 && CPU_COUNT(&mine) == 1 && CPU_ISSET(s.cpu, &mine))) bad |= 4;
      cpu_set_t theirs;
      ::sched_getaffinity(other_tid, sizeof theirs, &theirs);
      if (::sched_getscheduler(other_tid) != SCHED_OTHER) bad |= 8;
      if (r.pinned && CPU_COUNT(&theirs) > 0 && CPU_ISSET(s.cpu, &theirs)) bad |= 16;
      if (r.threads_moved != 1) bad |= 32;
      char name[16] = {};
      ::pthread_getname_np(::pthread_self(), name, sizeof name);
      if (std::string(name) != "tl-test-control") bad |= 64;
      if (!r.memory_locked && r.problems.empty()) bad |= 128;  // a failure must be said
    } catch (const std::exception&) {
      bad = 255;
    }
    stop = true;
    other.join();
    std::_Exit(bad);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(RealtimeSetup, BestEffortDoesWhatItReportsAndMovesTheOtherThreads) {
  if (test::underQemuUser()) GTEST_SKIP() << "qemu-user does not move another thread (sched_setaffinity of its tid)";
#ifdef TELELOCO_SHADOW_MEMORY
  GTEST_SKIP() << "mlockall under a sanitizer locks its shadow memory";
#endif
  RealtimeSettings s;
  s.policy = RealtimePolicy::kBestEffort;
  s.heap_bytes = 8 << 20;
  s.cpu = readRealtimeGrants().allowed_cpus.back();
  EXPECT_EQ(enterRealtimeInAChild(s), 0) << "bits: 1 lock, 2 FIFO, 4 pin, 8/16/32 other thread, 64 name, 128 silent";
}

TEST(RealtimeSetup, RequiredThrowsNamingTheStepThatFailed) {
#ifdef TELELOCO_SHADOW_MEMORY
  GTEST_SKIP() << "mlockall under a sanitizer locks its shadow memory";
#endif
  RealtimeSettings s;
  s.heap_bytes = 1 << 20;
  s.cpu = 1023;  // never a CPU of these machines: pinning fails on every machine
  const pid_t child = ::fork();
  if (child == 0) {
    try {
      enterRealtime(s, "tl-test");
    } catch (const std::runtime_error& e) {
      std::_Exit(contains(e.what(), "real-time set-up: ") ? 0 : 2);
    }
    std::_Exit(1);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "1: nothing thrown, 2: the message does not name the set-up";
}

}  // namespace
}  // namespace teleloco::hal
