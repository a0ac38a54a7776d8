// `teleloco latency`: what this machine gives a 1 kHz loop, measured like cyclictest. The loop is
// the executive's own, paced to the wall clock (absolute deadlines on CLOCK_MONOTONIC), doing the
// robot's and the station's real per-tick work — the HQP, the follower and base control, the
// supervisor, the leader or the mouse — on the simulated world's data: the world steps in the
// sleep phase, before the wall-clock sleep, so it never delays a wake-up. No device is opened.
// Then cyclictest (Debian's rt-tests) runs the same period, priority and CPU for as long, and
// both are printed side by side: what the machine gives, and what teleloco adds. A benchmark: it
// prints figures and never fails on them.

#include "firmware/latency_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "firmware/executive/timing_report.h"
#include "firmware/data_paths.h"
#include "firmware/option_names.h"
#include "firmware/sim/sim_report.h"
#include "firmware/sim/sim_run.h"
#include "hal/linux/realtime_setup.h"

namespace teleloco::cli {
namespace {

struct LatencyArguments {
  double seconds = 10.0;
  int priority = 80;
  int cpu = -1;
  exec::OperatorInterface interface = exec::OperatorInterface::kArm;
  bool cyclictest = true;
  std::string out = "/tmp/teleloco-latency";
};

/// cyclictest's histogram (-h): a line "<µs> <count>" per bucket, then "# Max Latencies: <µs>"
/// and "# Histogram Overflows: <count>". Its buckets are whole µs, as ours.
struct CyclictestRun {
  bool ran = false;
  std::string problem;
  exec::LatencyHistogram wake;
};

CyclictestRun runCyclictest(const LatencyArguments& a) {
  CyclictestRun run;
  char command[256];
  // Only integers from the command line reach the shell.
  std::snprintf(command, sizeof command,
                "cyclictest --quiet --mlockall --policy=fifo --priority=%d --interval=1000 --duration=%ds "
                "--histogram=%zu %s%s 2>&1",
                a.priority, static_cast<int>(a.seconds + 0.5), exec::LatencyHistogram::kBuckets,
                a.cpu >= 0 ? "--affinity=" : "", a.cpu >= 0 ? std::to_string(a.cpu).c_str() : "");
  std::FILE* pipe = ::popen(command, "r");
  if (pipe == nullptr) {
    run.problem = "cannot start cyclictest";
    return run;
  }
  char line[256];
  long max_us = -1, overflows = 0;
  std::string output;
  while (std::fgets(line, sizeof line, pipe) != nullptr) {
    output += line;
    long bucket = 0, count = 0;
    if (line[0] != '#' && std::sscanf(line, "%ld %ld", &bucket, &count) == 2) {
      for (long k = 0; k < count; ++k) run.wake.add(bucket * 1'000);
    }
    std::sscanf(line, "# Max Latencies: %ld", &max_us);
    std::sscanf(line, "# Histogram Overflows: %ld", &overflows);
  }
  const int status = ::pclose(pipe);
  for (long k = 0; k < overflows && max_us >= 0; ++k) run.wake.add(max_us * 1'000);
  run.ran = status == 0 && run.wake.count() > 0;
  if (!run.ran) run.problem = "cyclictest failed (exit " + std::to_string(status) + "): " + output.substr(0, 300);
  return run;
}

void printSideBySide(const exec::LatencyHistogram& ours, const CyclictestRun& theirs) {
  auto cell = [](const exec::LatencyHistogram& h, double q) {
    if (q >= 0) return exec::quantileText(h, q);
    char text[32];
    std::snprintf(text, sizeof text, "%.1f us", h.maxMicroseconds());
    return std::string(text);
  };
  std::printf("\nwake-up latency [us]   %-16s %-16s\n", "teleloco loop", theirs.ran ? "cyclictest" : "");
  const struct {
    const char* name;
    double q;
  } rows[] = {{"p50", 0.5}, {"p99", 0.99}, {"p99.9", 0.999}, {"max", -1.0}};
  for (const auto& r : rows) {
    std::printf("  %-20s %-16s %-16s\n", r.name, cell(ours, r.q).c_str(),
                theirs.ran ? cell(theirs.wake, r.q).c_str() : "");
  }
  std::printf("  %-20s %-16llu %-16s\n", ">= 1 ms (missed)", static_cast<unsigned long long>(ours.overflows()),
              theirs.ran ? std::to_string(theirs.wake.overflows()).c_str() : "");
}

int runLatency(const LatencyArguments& a) {
  hal::RealtimeSettings rt;
  rt.policy = hal::RealtimePolicy::kBestEffort;  // a measurement: it says what it could not get
  rt.priority = a.priority;
  rt.cpu = a.cpu;
  for (const std::string& missing : hal::checkRealtime(rt, hal::readRealtimeGrants())) {
    std::cout << "teleloco latency: not granted: " << missing << '\n';
  }
  simrun::SimOptions o;
  o.urdf = shippedFile("models/panda/panda.urdf");
  o.stack_config = shippedFile("config/follower_stack.yaml");
  o.experiment = simrun::Experiment::kPathTracking;
  o.interface = a.interface;
  o.realtime = true;
  o.time_limit = a.seconds;
  o.out = a.out;
  try {
    simrun::SimRun run(o);
    run.start();
    const hal::RealtimeReport report = hal::enterRealtime(rt, "tl-latency");
    run.restartPacing();
    std::cout << "teleloco latency: " << report.describe(rt) << "\nteleloco latency: " << a.seconds
              << " s of the robot's and the station's ticks at 1 kHz (" << simrun::toString(a.interface)
              << " interface) on the wall clock\n";
    run.runToEnd();
    const exec::LoopTiming& robot = run.executive().loopTiming();
    const exec::LoopTiming& station = run.stationExecutive().loopTiming();
    std::cout << exec::summaryLine("wake-up latency", robot.wake) << '\n'
              << exec::summaryLine("robot tick", robot.execution) << '\n'
              << exec::summaryLine("station tick", station.execution) << '\n'
              << "overruns (tick > 1 ms): robot " << robot.overruns << ", station " << station.overruns << "\n\n"
              << "wake-up latency histogram (bars: log of the count)\n"
              << exec::asciiHistogram(robot.wake, 30);
    CyclictestRun cyclictest;
    if (a.cyclictest) {
      std::cout << "\nteleloco latency: cyclictest for " << a.seconds << " s at the same period, priority and CPU\n"
                << std::flush;
      cyclictest = runCyclictest(a);
      if (!cyclictest.ran) std::cout << "teleloco latency: " << cyclictest.problem << '\n';
    }
    printSideBySide(robot.wake, cyclictest);
    nlohmann::json j = {{"seconds", a.seconds},
                        {"realtime", report.describe(rt)},
                        {"robot", exec::toJson(robot)},
                        {"station", exec::toJson(station)}};
    if (cyclictest.ran) j["cyclictest"] = {{"wake_latency", exec::toJson(cyclictest.wake)}};
    std::ofstream(a.out + "/latency.json") << j.dump(2) << '\n';
    std::cout << "outputs: " << a.out << "/latency.json\n";
    return kExitOk;
  } catch (const simrun::StartupError& e) {
    std::cerr << "teleloco latency: " << e.what() << '\n';
    return e.exitCode();
  }
}

}  // namespace

Subcommand addLatencyCommand(CLI::App& parent) {
  CLI::App* app = parent.add_subcommand(
      "latency", "Measure the 1 kHz loop's wake-up latency and tick time on this machine, beside cyclictest");
  auto a = std::make_shared<LatencyArguments>();
  app->add_option("--seconds", a->seconds, "how long each of the two runs")->check(CLI::Range(1.0, 3600.0))->capture_default_str();
  app->add_option("--priority", a->priority, "SCHED_FIFO priority of the loop (and of cyclictest)")
      ->check(CLI::Range(1, 99))
      ->capture_default_str();
  app->add_option("--cpu", a->cpu, "the CPU to pin both to (-1: not pinned)")->check(CLI::Range(-1, 1023))->capture_default_str();
  app->add_option("--interface", a->interface, "arm | mouse: the station's work in the loop")
      ->transform(oneOf(interfaceNames()));
  app->add_flag("!--no-cyclictest", a->cyclictest, "skip the cyclictest run");
  app->add_option("--out", a->out, "folder for latency.json and the simulation's log")->capture_default_str();
  return {app, [a] { return runLatency(*a); }};
}

}  // namespace teleloco::cli
