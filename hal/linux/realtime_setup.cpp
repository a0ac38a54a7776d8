#include "hal/linux/realtime_setup.h"

#include "hal/linux/thread_name.h"

#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <alloca.h>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace teleloco::hal {
namespace {

constexpr std::uint64_t kUnlimited = UINT64_MAX;
constexpr int kCapIpcLock = 14;
constexpr int kCapSysNice = 23;

std::uint64_t softLimit(int resource) {
  rlimit r{};
  if (::getrlimit(resource, &r) != 0) return 0;
  return r.rlim_cur == RLIM_INFINITY ? kUnlimited : static_cast<std::uint64_t>(r.rlim_cur);
}

/// The effective capability set from /proc/self/status ("CapEff:\t000001ffffffffff").
std::uint64_t effectiveCapabilities() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("CapEff:", 0) == 0) return std::stoull(line.substr(7), nullptr, 16);
  }
  return 0;
}

std::string cpuList(const std::vector<int>& cpus) {
  std::string text;
  for (const int c : cpus) {
    if (!text.empty()) text += ',';
    text += std::to_string(c);
  }
  return text.empty() ? "none" : text;
}

std::string describeLimit(std::uint64_t limit, const char* unit_of_bytes) {
  if (limit == kUnlimited) return "unlimited";
  return unit_of_bytes ? std::to_string(limit / 1024) + " KiB" : std::to_string(limit);
}

/// Touches `bytes` of this thread's stack below the caller's frame, so that the loop's deepest
/// calls never fault a stack page in. Not inlined: the alloca must be its own frame's.
[[gnu::noinline]] void prefaultStack(std::size_t bytes) {
  auto* stack = static_cast<volatile unsigned char*>(alloca(bytes));
  const long page = ::sysconf(_SC_PAGESIZE);
  for (std::size_t i = 0; i < bytes; i += static_cast<std::size_t>(page)) stack[i] = 0;
}

/// Faults `bytes` of heap in and keeps it: freed memory is neither trimmed nor unmapped, so the
/// allocator hands these pages out again instead of asking the kernel for new ones.
void prefaultHeap(std::size_t bytes) {
  ::mallopt(M_TRIM_THRESHOLD, -1);
  ::mallopt(M_MMAP_MAX, 0);
  auto* heap = static_cast<unsigned char*>(std::malloc(bytes));
  if (heap == nullptr) return;
  const long page = ::sysconf(_SC_PAGESIZE);
  for (std::size_t i = 0; i < bytes; i += static_cast<std::size_t>(page)) static_cast<volatile unsigned char*>(heap)[i] = 0;
  std::free(heap);
}

/// The other threads of this process onto SCHED_OTHER and, if the control thread is pinned, off
/// its CPU. Returns how many were moved; a thread that ends meanwhile is skipped.
int moveOtherThreads(int control_cpu, const std::vector<int>& allowed, std::vector<std::string>& problems) {
  cpu_set_t others;
  CPU_ZERO(&others);
  int other_cpus = 0;
  for (const int c : allowed) {
    if (c != control_cpu) {
      CPU_SET(c, &others);
      ++other_cpus;
    }
  }
  const pid_t self = ::gettid();
  int moved = 0;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/task", error)) {
    const pid_t tid = static_cast<pid_t>(std::stol(entry.path().filename().string()));
    if (tid == self) continue;
    const sched_param normal{0};
    if (::sched_setscheduler(tid, SCHED_OTHER, &normal) != 0 && errno != ESRCH) {
      problems.push_back("thread " + std::to_string(tid) + ": SCHED_OTHER: " + std::strerror(errno));
      continue;
    }
    if (control_cpu >= 0 && other_cpus > 0 && ::sched_setaffinity(tid, sizeof others, &others) != 0 && errno != ESRCH) {
      problems.push_back("thread " + std::to_string(tid) + ": affinity: " + std::strerror(errno));
      continue;
    }
    ++moved;
  }
  return moved;
}

}  // namespace

void validate(const RealtimeSettings& s) {
  if (s.priority < 1 || s.priority > 99) {
    throw std::invalid_argument("realtime.priority: must be in [1, 99], got " + std::to_string(s.priority));
  }
  if (s.cpu < -1 || s.cpu >= CPU_SETSIZE) {
    throw std::invalid_argument("realtime.cpu: must be -1 (not pinned) or a CPU number, got " + std::to_string(s.cpu));
  }
}

RealtimeGrants readRealtimeGrants() {
  RealtimeGrants g;
  utsname name{};
  if (::uname(&name) == 0) g.kernel = name.release;
  std::ifstream realtime("/sys/kernel/realtime");
  char flag = '0';
  g.preempt_rt = static_cast<bool>(realtime >> flag) && flag == '1';
  g.rtprio_limit = softLimit(RLIMIT_RTPRIO);
  g.memlock_limit = softLimit(RLIMIT_MEMLOCK);
  const std::uint64_t caps = effectiveCapabilities();
  g.cap_sys_nice = (caps >> kCapSysNice) & 1U;
  g.cap_ipc_lock = (caps >> kCapIpcLock) & 1U;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0) {
    for (int c = 0; c < CPU_SETSIZE; ++c) {
      if (CPU_ISSET(c, &set)) g.allowed_cpus.push_back(c);
    }
  }
  g.cpus = static_cast<int>(g.allowed_cpus.size());
  return g;
}

std::vector<std::string> missingRealtime(const RealtimeSettings& s, const RealtimeGrants& g) {
  std::vector<std::string> missing;
  if (!g.preempt_rt) {
    missing.push_back("the kernel " + g.kernel +
                      " is not PREEMPT_RT (/sys/kernel/realtime is not 1): install Debian's linux-image-rt-amd64 "
                      "(linux-image-rt-arm64 on arm64) and boot it");
  }
  if (!g.cap_sys_nice && g.rtprio_limit < static_cast<std::uint64_t>(s.priority)) {
    missing.push_back("SCHED_FIFO at priority " + std::to_string(s.priority) + " is not permitted (RLIMIT_RTPRIO is " +
                      describeLimit(g.rtprio_limit, nullptr) +
                      " and the process lacks CAP_SYS_NICE): run it from its systemd unit (LimitRTPRIO=" +
                      std::to_string(s.priority) + " or more), or add '<user> - rtprio 99' to "
                      "/etc/security/limits.d/teleloco.conf and log in again");
  }
  if (!g.cap_ipc_lock && g.memlock_limit != kUnlimited) {
    missing.push_back("locking memory is limited to " + describeLimit(g.memlock_limit, "bytes") +
                      " (RLIMIT_MEMLOCK) and the process lacks CAP_IPC_LOCK: run it from its systemd unit "
                      "(LimitMEMLOCK=infinity), or add '<user> - memlock unlimited' to "
                      "/etc/security/limits.d/teleloco.conf and log in again");
  }
  if (s.cpu >= 0) {
    bool allowed = false;
    for (const int c : g.allowed_cpus) allowed = allowed || c == s.cpu;
    if (!allowed) {
      missing.push_back("CPU " + std::to_string(s.cpu) + " is not one this process may run on (allowed: " +
                        cpuList(g.allowed_cpus) + "): set realtime.cpu to one of them, or -1");
    }
  }
  return missing;
}

std::vector<std::string> checkRealtime(const RealtimeSettings& s, const RealtimeGrants& g) {
  std::vector<std::string> missing = missingRealtime(s, g);
  if (missing.empty() || s.policy == RealtimePolicy::kBestEffort) return missing;
  std::string text = "not real-time:";
  for (const std::string& m : missing) text += "\n  - " + m;
  text += "\n  to run anyway (a development machine), set realtime.policy: best-effort";
  throw std::runtime_error(text);
}

namespace {

/// Throws with kRequired, else notes the problem in the report.
void fail(const RealtimeSettings& s, RealtimeReport& report, const std::string& what) {
  if (s.policy == RealtimePolicy::kRequired) throw std::runtime_error("real-time set-up: " + what);
  report.problems.push_back(what);
}

}  // namespace

void lockMemory(const RealtimeSettings& s, RealtimeReport& report) {
  if (::mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    report.memory_locked = true;
  } else {
    fail(s, report, std::string("mlockall: ") + std::strerror(errno));
  }
  prefaultHeap(s.heap_bytes);
  prefaultStack(s.stack_bytes);
}

void scheduleControlThread(const RealtimeSettings& s, const char* thread_name, RealtimeReport& report) {
  const std::vector<int> allowed = readRealtimeGrants().allowed_cpus;  // before this thread is pinned
  const sched_param fifo{s.priority};
  const int fifo_error = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &fifo);
  if (fifo_error == 0) {
    report.fifo = true;
  } else {
    fail(s, report, "SCHED_FIFO " + std::to_string(s.priority) + ": " + std::strerror(fifo_error));
  }
  if (s.cpu >= 0) {
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(s.cpu, &one);
    const int pin_error = ::pthread_setaffinity_np(::pthread_self(), sizeof one, &one);
    if (pin_error == 0) {
      report.pinned = true;
    } else {
      fail(s, report, "pin to CPU " + std::to_string(s.cpu) + ": " + std::strerror(pin_error));
    }
  }
  std::vector<std::string> thread_problems;
  report.threads_moved = moveOtherThreads(s.cpu, allowed, thread_problems);
  for (const std::string& p : thread_problems) fail(s, report, p);
  nameThisThread(thread_name);
}

RealtimeReport enterRealtime(const RealtimeSettings& s, const char* thread_name) {
  RealtimeReport report;
  lockMemory(s, report);
  scheduleControlThread(s, thread_name, report);
  return report;
}

std::string RealtimeReport::describe(const RealtimeSettings& s) const {
  std::string text = fifo ? "SCHED_FIFO " + std::to_string(s.priority) : std::string("SCHED_OTHER (no SCHED_FIFO)");
  text += pinned ? " on CPU " + std::to_string(s.cpu) : std::string(" on any CPU");
  text += memory_locked ? ", memory locked" : ", memory NOT locked";
  text += ", " + std::to_string(s.heap_bytes >> 20) + " MiB heap and " + std::to_string(s.stack_bytes >> 10) +
          " KiB stack pre-faulted, " + std::to_string(threads_moved) + " other thread(s) on SCHED_OTHER";
  if (pinned) text += " off CPU " + std::to_string(s.cpu);
  for (const std::string& p : problems) text += "; failed: " + p;
  return text;
}

}  // namespace teleloco::hal
