#pragma once
/// @file realtime_setup.h
/// The real-time set-up of a deployed program, in one place. At start-up, before any device is
/// opened, checkRealtime() asks what the vendor's client asks (libfranka's RealtimeConfig): is
/// the kernel PREEMPT_RT, may this process use SCHED_FIFO at the priority and lock its memory —
/// and refuses to start unless the configuration says `policy: best-effort`, naming what is
/// missing and how to grant it. Before the devices start, lockMemory() locks memory (mlockall),
/// pre-faults the heap and the stack and keeps freed memory in the process; just before the
/// loop, scheduleControlThread() puts the control thread on SCHED_FIFO at its priority, pins it
/// to its CPU and names it, and moves the threads that exist by then (CSV writer, evdev reader,
/// status line: anything that may block) to SCHED_OTHER on the other CPUs. Start-up only:
/// nothing here runs per tick.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace teleloco::hal {

enum class RealtimePolicy : std::uint8_t {
  kRequired,    ///< start only with every item granted
  kBestEffort,  ///< take what is granted and say what is not (a development machine, CI)
};

struct RealtimeSettings {
  RealtimePolicy policy = RealtimePolicy::kRequired;
  int priority = 80;                       ///< the control thread's SCHED_FIFO priority, [1, 99]
  int cpu = -1;                            ///< the control thread's CPU; −1: not pinned
  std::size_t stack_bytes = 512 * 1024;    ///< of the control thread's stack, pre-faulted
  std::size_t heap_bytes = 64 * 1024 * 1024;  ///< of heap, pre-faulted and kept
};

/// Throws std::invalid_argument naming the field, its value and range.
void validate(const RealtimeSettings& settings);

/// What the machine grants this process (readRealtimeGrants reads it; tests build their own).
struct RealtimeGrants {
  std::string kernel;               ///< the release (uname -r), for messages
  bool preempt_rt = false;          ///< /sys/kernel/realtime reads 1
  std::uint64_t rtprio_limit = 0;   ///< RLIMIT_RTPRIO soft limit (UINT64_MAX: unlimited)
  std::uint64_t memlock_limit = 0;  ///< RLIMIT_MEMLOCK soft limit [bytes] (UINT64_MAX: unlimited)
  bool cap_sys_nice = false;        ///< SCHED_FIFO at any priority whatever the limit
  bool cap_ipc_lock = false;        ///< mlockall whatever the limit
  int cpus = 1;                     ///< CPUs this process may run on
  std::vector<int> allowed_cpus;    ///< which
};

RealtimeGrants readRealtimeGrants();

/// Each item the settings need and the machine does not grant, as one sentence that says what is
/// missing and how to grant it. Empty: everything is granted.
std::vector<std::string> missingRealtime(const RealtimeSettings& settings, const RealtimeGrants& grants);

/// The start-up check. kRequired with something missing: throws std::runtime_error listing every
/// item, and how to run anyway. kBestEffort: returns the missing items, for the program to print.
std::vector<std::string> checkRealtime(const RealtimeSettings& settings, const RealtimeGrants& grants);

/// What the set-up did.
struct RealtimeReport {
  bool memory_locked = false;
  bool fifo = false;
  bool pinned = false;
  int threads_moved = 0;              ///< other threads put on SCHED_OTHER off the control CPU
  std::vector<std::string> problems;  ///< what failed (only with kBestEffort: kRequired throws)
  /// "SCHED_FIFO 80 on CPU 1, memory locked, 64 MiB heap and 512 KiB stack pre-faulted, 2 other
  /// threads on SCHED_OTHER off CPU 1"
  std::string describe(const RealtimeSettings& settings) const;
};

/// The two steps, each throwing std::runtime_error naming the step and the cause when it fails
/// with kRequired (with kBestEffort the report notes it). lockMemory: before the devices start
/// (it takes milliseconds: an arm streaming in torque control would meanwhile count its commands
/// lost); mlockall, heap and stack pre-faulted, freed memory kept. scheduleControlThread: on the
/// control thread just before its loop, once the other threads exist (threads created afterwards
/// would inherit its policy and CPU); SCHED_FIFO, pinned, named (at most 15 characters), the
/// other threads moved to SCHED_OTHER off its CPU. Microseconds.
void lockMemory(const RealtimeSettings& settings, RealtimeReport& report);
void scheduleControlThread(const RealtimeSettings& settings, const char* thread_name, RealtimeReport& report);

/// Both at once (a program without devices: `teleloco latency`, the tests).
RealtimeReport enterRealtime(const RealtimeSettings& settings, const char* thread_name);

}  // namespace teleloco::hal
