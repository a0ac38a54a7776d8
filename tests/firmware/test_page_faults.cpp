// Zero page faults in steady state (issue #11 §3): after a warm-up, 10 s of the robot's and the
// station's ticks in lockstep, on the thread that runs them, with its minor and major fault
// counts (getrusage RUSAGE_THREAD) unchanged. The set-up is the deployed programs' own
// (hal::enterRealtime: memory locked, heap and stack pre-faulted). The physics and the synthetic
// operator step in the lockstep sleep, between the ticks, and are not counted: on a robot they
// are the hardware and the person.
#include <gtest/gtest.h>

#include <sys/mman.h>
#include <sys/resource.h>

#include <cstdio>

#include "hal/linux/realtime_setup.h"
#include "tests/firmware/sim_runs.h"

namespace teleloco::test {
namespace {

using simrun::Experiment;
using Interface = exec::OperatorInterface;

struct Faults {
  long minor = 0;
  long major = 0;
};

Faults threadFaults() {
  rusage usage{};
  ::getrusage(RUSAGE_THREAD, &usage);
  return {usage.ru_minflt, usage.ru_majflt};
}

TEST(PageFaults, TenSecondsOfTicksFaultNoPageIn) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "the sanitizer's allocator and shadow memory fault pages by design";
#endif
  {  // the counter sees a fault: a fresh anonymous page, touched before memory is locked
    void* page = ::mmap(nullptr, 4096, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    ASSERT_NE(page, MAP_FAILED);
    const Faults before = threadFaults();
    *static_cast<volatile char*>(page) = 1;
    EXPECT_GE(threadFaults().minor - before.minor, 1);
    ::munmap(page, 4096);
  }
  hal::RealtimeSettings rt;
  rt.policy = hal::RealtimePolicy::kBestEffort;
  rt.priority = 1;  // the lowest SCHED_FIFO priority: the test must not starve its machine
  const hal::RealtimeReport report = hal::enterRealtime(rt, "tl-test-ticks");
  std::printf("set-up: %s\n", report.describe(rt).c_str());
  if (!report.memory_locked) GTEST_SKIP() << "memory cannot be locked here: " << report.describe(rt);

  constexpr std::uint64_t kWarmUp = 2'000, kMeasured = 10'000;  // ticks of 1 ms
  for (Experiment experiment : {Experiment::kPathTracking, Experiment::kTargetSelection}) {
    for (Interface interface : {Interface::kArm, Interface::kMouse}) {
      simrun::SimOptions options = simOptions(experiment, interface, true, 1, "faults");
      simrun::SimRun run(options);
      run.start();
      hal::Nanoseconds deadline = run.clock().now();
      Faults during;
      std::uint64_t ticks = 0;
      for (; ticks < kWarmUp + kMeasured && !run.finished(); ++ticks) {
        const Faults before = threadFaults();
        run.tick();  // the station's tick and the robot's
        const Faults after = threadFaults();
        if (ticks >= kWarmUp) {
          during.minor += after.minor - before.minor;
          during.major += after.major - before.major;
        }
        deadline += hal::kMillisecond;
        run.idle();
        run.clock().sleepUntil(deadline);
      }
      const char* name = simrun::toString(experiment);
      std::printf("%s / %s: %llu ticks measured, %ld minor and %ld major faults\n", name,
                  simrun::toString(interface), static_cast<unsigned long long>(ticks - kWarmUp), during.minor,
                  during.major);
      EXPECT_EQ(ticks, kWarmUp + kMeasured) << name << ": the experiment ended before 12 s";
      EXPECT_EQ(during.minor, 0) << name << " / " << simrun::toString(interface);
      EXPECT_EQ(during.major, 0) << name << " / " << simrun::toString(interface);
    }
  }
}

}  // namespace
}  // namespace teleloco::test
