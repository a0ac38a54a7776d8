#include "firmware/sim/sim_report.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>

#include "firmware/executive/timing_report.h"

namespace teleloco::simrun {

namespace {

/// s as a gnuplot string literal: single-quoted, a quote inside doubled (gnuplot's rule).
std::string gnuplotString(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

/// gnuplot on the script, its errors into error_file; no shell between (the paths are the user's).
/// Returns "" or what went wrong.
std::string runGnuplot(const std::string& script, const std::string& error_file) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, error_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::string program = "gnuplot";
  std::string argument = script;
  char* argv[] = {program.data(), argument.data(), nullptr};
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return std::string("gnuplot could not be started: ") + std::strerror(spawned);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return "gnuplot failed (see " + error_file + ")";
  return {};
}

}  // namespace

nlohmann::json experimentMetrics(const SimExperiment& experiment) {
  nlohmann::json j;
  if (const sim::PathTrackingReferee* path = experiment.pathTracking()) {
    const PathTrackingMetrics& m = path->metrics();
    j["e_rms"] = m.rms();
    j["e_mean"] = m.mean();
    j["e_std"] = m.standardDeviation();
    j["mu_m"] = m.meanManipulability();
    j["t_task"] = path->taskTime();
    j["t_draw"] = path->drawTime();
    j["turns"] = path->turns();
    j["completed"] = path->done();
  } else if (const sim::TargetSelectionReferee* target = experiment.targetSelection()) {
    const TargetScore& s = target->score();
    j["hits"] = {{"red", s.red}, {"yellow", s.yellow}, {"green", s.green}};
    j["wrong"] = s.wrong;
    j["score"] = s.score();
    j["touches"] = target->touches();
    j["completed"] = target->done();
  }
  return j;
}


const char* toString(Experiment experiment) {
  return experiment == Experiment::kPathTracking ? "path-tracking" : "target-selection";
}

const char* toString(exec::OperatorInterface interface) {
  return interface == exec::OperatorInterface::kArm ? "arm" : "mouse";
}

std::string metricsJson(const SimRun& run, const SimSummary& summary) {
  const SimOptions& o = run.options();
  nlohmann::json j;
  j["experiment"] = toString(o.experiment);
  j["interface"] = toString(o.interface);
  j["manipulability"] = o.manipulability;
  j["seed"] = o.seed;
  j["metrics"] = experimentMetrics(run.experiment());
  j["sim_seconds"] = summary.sim_seconds;
  j["wall_seconds"] = summary.wall_seconds;
  j["real_time_factor"] = summary.wall_seconds > 0 ? summary.sim_seconds / summary.wall_seconds : 0.0;
  j["ticks"] = summary.ticks;
  j["log_records"] = summary.records;
  j["dropped_records"] = run.robot().droppedRecords();
  j["faults"] = run.robot().faultsSeen();
  const RobotExecutive& exec = run.executive();
  nlohmann::json timing = nlohmann::json::object();
  for (std::size_t i = 0; i < exec::RobotSystem::kTasks; ++i) {
    const exec::TaskTiming& t = exec.timing()[i];
    timing[exec.table()[i].name] = {{"runs", t.runs},
                                    {"mean_us", t.meanMicroseconds()},
                                    {"max_us", 1e-3 * double(t.max)},
                                    {"p99_bound_us", t.quantileBoundMicroseconds(0.99)},
                                    {"budget_us", 1e-3 * double(exec.table()[i].budget)},
                                    {"overruns", t.overruns}};
  }
  timing["tick"] = exec::toJson(exec.loopTiming());
  j["timing"] = timing;
  return j.dump(2);
}

void printSummary(std::ostream& out, const SimRun& run, const SimSummary& summary) {
  const SimOptions& o = run.options();
  const nlohmann::json m = experimentMetrics(run.experiment());
  out << "teleloco sim: " << toString(o.experiment) << ", " << toString(o.interface)
      << " interface, manipulability " << (o.manipulability ? "on" : "off") << ", seed " << o.seed
      << '\n';
  out << std::fixed << std::setprecision(4);
  auto row = [&](const char* name, const std::string& value) {
    out << "  " << std::left << std::setw(22) << name << value << '\n';
  };
  for (const auto& [key, value] : m.items()) {
    if (value.is_object()) {
      std::string text;
      for (const auto& [k, v] : value.items()) text += k + " " + v.dump() + "  ";
      row(key.c_str(), text);
    } else {
      row(key.c_str(), value.dump());
    }
  }
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.1f s in %.2f s (%.1fx real time)", summary.sim_seconds,
                summary.wall_seconds,
                summary.wall_seconds > 0 ? summary.sim_seconds / summary.wall_seconds : 0.0);
  row("simulated", buffer);
  std::snprintf(buffer, sizeof buffer, "mean %.1f us, max %.1f us",
                run.executive().loopTiming().execution.meanMicroseconds(),
                run.executive().loopTiming().execution.maxMicroseconds());
  row("executive tick", buffer);
  row("faults", std::to_string(run.robot().faultsSeen()));
  row("outputs", o.out + "/{log.csv, metrics.json, *.png}");
}

std::string drawPlots(const SimRun& run) {
  return drawPlots(run.options().out, "log.csv", run.options().experiment, run.layout(), true);
}

std::string drawPlots(const std::string& dir, const std::string& csv, Experiment experiment,
                      const sim::SceneLayout& layout, bool with_mode) {
  const std::string script = dir + "/plots.gp";
  std::ofstream gp(script);
  if (!gp) return script + ": cannot write";
  // Columns are found by name in the CSV header (gnuplot's columnheader), so the script does
  // not depend on the column order.
  gp << "set datafile separator ','\nset key autotitle columnhead\n"
     << "set terminal pngcairo size 1000,500 noenhanced\n";
  const bool path = experiment == Experiment::kPathTracking;
  if (path) {
    const sim::Circle& c = layout.table.path;
    gp << "cx=" << c.centre.x() << "; cy=" << c.centre.y() << "; r=" << c.radius << "\n"
       << "d(x,y)=sqrt((x-cx)**2+(y-cy)**2)\n";
    gp << "set output " << gnuplotString(dir + "/tip_xy.png") << "\nset xlabel 't [s]'\nset ylabel '[m]'\n"
       << "plot " << gnuplotString(dir + '/' + csv) << " using 'time':'truth_tip0' with lines title 'x_EE', "
       << "'' using 'time':(cx+r*(column('truth_tip0')-cx)/d(column('truth_tip0'),column('truth_tip1'))) "
          "with lines dt 2 title 'x on path', "
       << "'' using 'time':'truth_tip1' with lines title 'y_EE', "
       << "'' using 'time':(cy+r*(column('truth_tip1')-cy)/d(column('truth_tip0'),column('truth_tip1'))) "
          "with lines dt 2 title 'y on path'\n";
    gp << "set output " << gnuplotString(dir + "/tip_path.png") << "\nset size ratio -1\nset xlabel 'x [m]'\n"
       << "set ylabel 'y [m]'\nset parametric\nset trange [0:2*pi]\n"
       << "plot " << gnuplotString(dir + '/' + csv) << " using 'truth_tip0':'truth_tip1' with lines title 'tip', "
       << "cx+r*cos(t),cy+r*sin(t) with lines lw 2 title 'target path'\n"
       << "unset parametric\nset size noratio\n";
  } else {
    gp << "set output " << gnuplotString(dir + "/tip_xy.png") << "\nset xlabel 't [s]'\nset ylabel '[m]'\n"
       << "plot " << gnuplotString(dir + '/' + csv) << " using 'time':'truth_tip0' with lines title 'x_EE', "
       << "'' using 'time':'truth_tip1' with lines title 'y_EE', "
       << "'' using 'time':'truth_tip2' with lines title 'z_EE'\n";
  }
  gp << "set output " << gnuplotString(dir + "/manipulability.png") << "\nset xlabel 't [s]'\nset ylabel 'm(q)'\n"
     << "plot " << gnuplotString(dir + '/' + csv) << " using 'time':'m' with lines title 'm(q)'"
     << (with_mode ? ", '' using 'time':(column('control_mode')*0.02) with steps title 'manipulation mode (0.02)'" : "")
     << '\n';
  gp.close();
  return runGnuplot(script, dir + "/gnuplot.err");
}

}  // namespace teleloco::simrun
