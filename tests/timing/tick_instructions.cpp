// Worst-case work per tick as an instruction count (issue #11 §3), independent of the machine's
// speed: the follower's tick (the robot's executive), the leader's and the mouse's (the
// station's), on fixed trajectories — the lockstep simulation of path tracking with the arm and
// of target selection with the mouse (every mode switch, the approach, the drawing, the
// anchoring) — and the follower's HQP tick on the four recorded regimes (nominal, bounds active,
// near a joint limit, near a singularity). Under callgrind each tick is collected alone and
// dumped as one part of one combined file; this program runs itself under valgrind, reads the
// parts, prints instructions per tick (median and max, and the HQP's iterations at the max) and
// holds each maximum against its bound in the repository: more than 10 % above fails. A bound is
// only raised by a commit that says why (`--write` rewrites the file from a run).
//
//   tick_instructions --bounds FILE [--write] [--valgrind PATH]

#include <sys/wait.h>
#include <unistd.h>
#include <valgrind/callgrind.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "control/hqp/stack.h"
#include "firmware/sim/sim_run.h"
#include "tests/support/hqp_scenarios.h"
#include "tests/support/panda.h"
#include "tests/support/source_dir.h"

namespace teleloco::timing {
namespace {

constexpr double kTolerance = 0.10;

// --- in the child, under callgrind

/// Collects exactly `work` and dumps it as one part named `label` (which carries the scenario and
/// the HQP's iterations, "follower|path-tracking, arm|5").
template <class Work>
void measure(const char* kind, const char* scenario, Work work) {
  CALLGRIND_TOGGLE_COLLECT;
  const int iterations = work();
  CALLGRIND_TOGGLE_COLLECT;
  char label[160];
  std::snprintf(label, sizeof label, "%s|%s|%d", kind, scenario, iterations);
  CALLGRIND_DUMP_STATS_AT(label);
}

simrun::SimOptions simOptions(simrun::Experiment experiment, exec::OperatorInterface interface) {
  simrun::SimOptions o;
  o.experiment = experiment;
  o.interface = interface;
  o.seed = 1;
  o.urdf = std::string(teleloco::test::sourceDir()) + "/models/panda/panda.urdf";
  o.stack_config = std::string(teleloco::test::sourceDir()) + "/config/follower_stack.yaml";
  o.out = (std::filesystem::temp_directory_path() / "teleloco_tick_instructions").string();
  // Short trials with every phase: the approach, the switch, the drawing / the targets.
  o.length.path_turns = 0.25;
  o.length.approach_scale = 0.05;
  o.length.target_seconds = 6.0;
  o.time_limit = 12.0;
  return o;
}

/// Every tick of one short experiment: the station's tick as `station_kind`, the robot's as
/// "follower", in the lockstep order of SimRun::tick().
void measureExperiment(simrun::Experiment experiment, exec::OperatorInterface interface, const char* station_kind,
                       const char* scenario) {
  simrun::SimRun run(simOptions(experiment, interface));
  run.start();
  hal::Nanoseconds deadline = run.clock().now();
  const exec::RobotSystem& robot = run.robot();
  for (int tick = 0; tick < 12'000 && !run.finished(); ++tick) {
    measure(station_kind, scenario, [&] {
      run.stationExecutive().tick();
      return 0;
    });
    measure("follower", scenario, [&] {
      run.executive().tick();
      return robot.followerArm().solverResult().iterations;
    });
    deadline += hal::kMillisecond;
    run.idle();
    run.clock().sleepUntil(deadline);
  }
}

void measureHqpRegimes() {
  for (int which = 0; which < test::kHqpScenarios; ++which) {
    const std::vector<test::HqpTick>& ticks = test::hqpScenario(which);
    auto stack = std::make_unique<TaskStack>(test::pandaModel(), StackSettings::paperDefaults());
    const std::string scenario = test::hqpScenarioName(which);
    for (const test::HqpTick& t : ticks) {
      measure("follower HQP", scenario.c_str(), [&] { return stack->update(*t.data, t.reference, t.qd_previous).iterations; });
    }
  }
}

int child() {
  measureHqpRegimes();
  measureExperiment(simrun::Experiment::kPathTracking, exec::OperatorInterface::kArm, "leader", "path tracking, arm");
  measureExperiment(simrun::Experiment::kTargetSelection, exec::OperatorInterface::kMouse, "mouse",
                    "target selection, mouse");
  return 0;
}

// --- in the parent

struct Series {
  std::vector<std::uint64_t> counts;
  std::uint64_t max = 0;
  int iterations_at_max = 0;
};

/// "<kind>|<scenario>" → its ticks, from a combined callgrind file.
std::map<std::string, Series> readParts(const std::string& path) {
  std::map<std::string, Series> series;
  std::ifstream in(path);
  std::string line, label;
  const std::string trigger = "desc: Trigger: Client Request: ";
  while (std::getline(in, line)) {
    if (line.rfind(trigger, 0) == 0) {
      label = line.substr(trigger.size());
    } else if (line.rfind("summary: ", 0) == 0 && !label.empty()) {
      const std::uint64_t count = std::stoull(line.substr(9));
      const std::size_t bar = label.rfind('|');
      Series& s = series[label.substr(0, bar)];
      s.counts.push_back(count);
      if (count > s.max) {
        s.max = count;
        s.iterations_at_max = std::stoi(label.substr(bar + 1));
      }
      label.clear();
    }
  }
  return series;
}

std::map<std::string, std::uint64_t> readBounds(const std::string& path) {
  std::map<std::string, std::uint64_t> bounds;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::size_t tab = line.rfind('\t');
    if (tab != std::string::npos) bounds[line.substr(0, tab)] = std::stoull(line.substr(tab + 1));
  }
  return bounds;
}

/// self: this program; it runs its copy without debug information (self + ".nodebug", made by the
/// build), whose parts then carry one cost line per function instead of one per inlined source
/// line — the same code (-g never changes it), a tenth of the output. Counts still move by a few
/// instructions from run to run of different builds: Eigen's vectorised loops peel by the
/// alignment of the heap addresses they get — one reason for the 10 % margin.
int parent(const std::string& self, const std::string& valgrind, const std::string& bounds_path, bool write) {
  // Gigabytes of parts, read once: in memory (/dev/shm) where there is one, so that writing them
  // back to a disk never stalls the tests that run after this one.
  const std::filesystem::path folder =
      std::filesystem::is_directory("/dev/shm") ? std::filesystem::path("/dev/shm") : std::filesystem::temp_directory_path();
  const std::string out = (folder / ("teleloco_tick_instructions." + std::to_string(::getpid()) + ".callgrind")).string();
  std::filesystem::remove(out);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string file = "--callgrind-out-file=" + out;
    ::execlp(valgrind.c_str(), valgrind.c_str(), "--tool=callgrind", "--collect-atstart=no", "--combine-dumps=yes",
             "--dump-instr=no", "-q", file.c_str(), (self + ".nodebug").c_str(),
             "--child", static_cast<char*>(nullptr));
    std::perror("tick_instructions: cannot run valgrind");
    std::_Exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "tick_instructions: the run under callgrind failed (status %d)\n", status);
    return 1;
  }
  const std::map<std::string, Series> series = readParts(out);
  std::filesystem::remove(out);  // gigabytes: one part per tick
  const std::map<std::string, std::uint64_t> bounds = readBounds(bounds_path);
  std::printf("%-46s %7s %10s %10s %10s %6s\n", "instructions per tick", "ticks", "median", "max", "bound", "it@max");
  int failures = 0;
  std::ostringstream written;
  written << "# The largest instruction count per tick (callgrind, the default preset's build) that each\n"
             "# series may reach; tick_instructions fails above 110 % of it. Raise one only in a commit\n"
             "# that says why. Written by `tick_instructions --write`.\n";
  for (const auto& [name, s] : series) {
    std::vector<std::uint64_t> sorted = s.counts;
    std::sort(sorted.begin(), sorted.end());
    const std::uint64_t median = sorted[sorted.size() / 2];
    const auto bound = bounds.find(name);
    const bool over = bound != bounds.end() && double(s.max) > (1.0 + kTolerance) * double(bound->second);
    std::printf("%-46s %7zu %10llu %10llu %10s %6d%s\n", name.c_str(), s.counts.size(),
                static_cast<unsigned long long>(median), static_cast<unsigned long long>(s.max),
                bound == bounds.end() ? "none" : std::to_string(bound->second).c_str(), s.iterations_at_max,
                over ? "  OVER" : "");
    if (bound == bounds.end() && !write) {
      std::fprintf(stderr, "tick_instructions: %s has no bound in %s\n", name.c_str(), bounds_path.c_str());
      ++failures;
    }
    failures += over;
    written << name << '\t' << s.max << '\n';
  }
  for (const auto& [name, bound] : bounds) {
    if (series.count(name) == 0) {
      std::fprintf(stderr, "tick_instructions: %s is in %s but was not measured\n", name.c_str(), bounds_path.c_str());
      ++failures;
    }
  }
  if (series.empty()) {
    std::fprintf(stderr, "tick_instructions: no ticks in %s\n", out.c_str());
    return 1;
  }
  if (write) {
    std::ofstream(bounds_path) << written.str();
    std::printf("bounds written to %s\n", bounds_path.c_str());
    return 0;
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace
}  // namespace teleloco::timing

int main(int argc, char** argv) {
  std::string bounds, valgrind = "valgrind";
  bool write = false, child = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--child") child = true;
    if (arg == "--write") write = true;
    if (arg == "--bounds" && i + 1 < argc) bounds = argv[++i];
    if (arg == "--valgrind" && i + 1 < argc) valgrind = argv[++i];
  }
  if (child) {
    if (!RUNNING_ON_VALGRIND) {
      std::fprintf(stderr, "tick_instructions --child: only under callgrind\n");
      return 2;
    }
    return teleloco::timing::child();
  }
  if (bounds.empty()) {
    std::fprintf(stderr, "usage: tick_instructions --bounds FILE [--write] [--valgrind PATH]\n");
    return 2;
  }
  return teleloco::timing::parent(std::filesystem::canonical("/proc/self/exe").string(), valgrind, bounds, write);
}
