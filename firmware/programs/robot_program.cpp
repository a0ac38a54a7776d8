// `teleloco robot --config FILE`: the robot's computer — the follower arm over the arm protocol,
// the base's four drives over CiA 402 on SocketCAN, the link to the station, the HQP and the
// follower and base control with the supervisor, telemetry to CSV; one executive at 1 kHz with
// the base's bus exchange in its own frame.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>

#include "control/model/model.h"
#include "firmware/executive/executive.h"
#include "firmware/executive/timing_report.h"
#include "firmware/option_names.h"
#include "firmware/programs/program_commands.h"
#include "firmware/programs/program_config.h"
#include "firmware/programs/program_run.h"
#include "firmware/programs/stop_signal.h"
#include "firmware/programs/arm_paced_loop.h"
#include "firmware/teleop/robot_system.h"
#include "hal/linux/realtime_clock.h"
#include "hal/linux/can_transports.h"

namespace teleloco::cli {
namespace {

struct RobotArguments {
  std::string config;
  std::string out = ".";
  double time_scale = 0.0;  ///< overrides the file's when > 0
  std::optional<hal::RealtimePolicy> realtime;  ///< overrides the file's realtime.policy
};

/// The link's drops by reason, by name (docs/protocols.md §1.8, §4.7).
nlohmann::json droppedByReason(const wire::DropCounters& dropped) {
  nlohmann::json out = nlohmann::json::object();
  for (std::size_t r = 1; r < static_cast<std::size_t>(wire::DropReason::kCount); ++r) {
    out[wire::toString(static_cast<wire::DropReason>(r))] = dropped.by_reason[r];
  }
  return out;
}

/// The end-of-run summary a HIL script reads (and a person, in the terminal).
void writeSummary(const std::string& path, const exec::RobotSystem& robot, const exec::LoopTiming& timing,
                  std::uint64_t ticks, std::uint64_t late, const hal::UdpArm& arm, const hal::Cia402Base& base,
                  const hal::UdpRobotLink& link, const exec::RobotSettings& settings) {
  const nlohmann::json summary = {{"ticks", ticks},
                                  {"stale_timeout_s", hal::toSeconds(settings.stale_timeout)},
                                  {"unpaced_ticks", late},
                                  {"faults_seen", robot.faultsSeen()},
                                  {"faults_at_end", robot.faults()},
                                  {"link_state_at_end", int(robot.linkState())},
                                  {"dropped_records", robot.droppedRecords()},
                                  {"arm_states_lost", arm.counters().states_lost},
                                  {"arm_link_lost", arm.counters().link_lost},
                                  {"arm_longest_gap_s", hal::toSeconds(arm.counters().longest_gap)},
                                  {"base_fault", int(base.fault())},
                                  {"link_received", link.counters().received},
                                  {"link_dropped", droppedByReason(link.counters().dropped)},
                                  {"link_bindings", link.counters().bindings},
                                  {"link_round_trip_s", link.quality().round_trip},
                                  {"timing", exec::toJson(timing)}};
  std::ofstream(path) << summary.dump(2) << '\n';
}

/// The devices and the loop, once the configuration and the model are read.
int runRobotLoop(const RobotArguments& arguments, const programs::RobotConfig& config, const Model& model) {
  hal::RealtimeReport realtime = programs::prepareRealtime("robot", config.realtime);
  hal::ScaledClock clock(config.time.time_scale);
  hal::UdpArm arm(config.arm, clock);
  const std::unique_ptr<can::Transport> bus = can::openTransport(config.can_interface);
  hal::Cia402Base base(config.base, *bus, clock);
  hal::UdpRobotLink link(config.link, clock);
  exec::TelemetryRing ring;
  exec::CsvLogWriter writer(arguments.out + "/" + config.log, ring);
  programs::StopCondition stop(clock, config.duration);
  exec::RobotSystem robot(model, config.control, exec::RobotDevices{arm, base, link}, ring, &stop);
  const int base_divider = static_cast<int>(config.base.cycle / hal::kMillisecond);
  exec::Executive<exec::RobotSystem, exec::RobotSystem::kTasks> executive(
      clock, robot, exec::RobotSystem::frameTable(base_divider), hal::kMillisecond, &hal::monotonicNow);
  // The writer thread before the bring-up: once the arm is in torque control it wants a command
  // every period, and a thread created then (its stack faulted in whole under mlockall) can take
  // longer than its 20 missed commands (a station that started its thread after its arm saw the
  // leader's reflex). The scheduling after it, so that it also moves the threads the bring-up
  // starts (the station's evdev readers) to SCHED_OTHER, off the control CPU.
  writer.start();
  std::cerr << "teleloco robot: bringing up the arm, the base and the link\n";
  robot.start();
  programs::enterRealtimeLoop("robot", config.realtime, realtime);
  // The operator's engage on recoverable faults: the devices recovered between two ticks, each
  // outcome said by name (what needs a person, why).
  const auto recover = [&] {
    if (!robot.recoveryWanted()) return;
    std::cerr << "teleloco robot: at " << std::fixed << std::setprecision(3) << hal::toSeconds(clock.now())
              << " s recovering on the operator's engage (faults 0x" << std::hex << robot.faults() << std::dec << ")\n"
              << std::defaultfloat;
    const exec::RecoveryReport report = robot.recover(clock.now());
    if (report.base) std::cerr << "teleloco robot: the base is back (drives reset and enabled)\n";
    if (report.follower) std::cerr << "teleloco robot: the follower arm is back in torque control, re-taken\n";
    if (*report.refused != '\0') {
      std::cerr << "teleloco robot: recovery refused: " << report.refused
                << (report.needs_person ? " -- it needs a person: refused " + std::to_string(exec::kRecoveryAttempts) +
                                              " times; the robot stays in its safe state until restarted"
                                        : std::string())
                << '\n';
    }
  };
  const programs::PacedRun run = programs::runPacedByArm(executive, arm, config.time.time_scale,
                                                         [&] { return robot.finished(); }, recover);
  const std::uint64_t ticks = run.ticks;
  robot.stop();  // outputs safe first, then the files
  writer.stop();
  writeSummary(arguments.out + "/robot-summary.json", robot, executive.loopTiming(), ticks, run.unpaced, arm, base,
               link, config.control);
  std::cerr << "teleloco robot: " << exec::summaryLine("wake-up latency", executive.loopTiming().wake) << "\n"
            << "teleloco robot: " << exec::summaryLine("tick", executive.loopTiming().execution) << '\n';
  std::cerr << "teleloco robot: stopped" << (programs::stopSignal() ? " by a signal" : "") << " after " << ticks
            << " ticks (" << run.unpaced << " without a fresh arm state), faults seen 0x" << std::hex << robot.faultsSeen()
            << std::dec << ", " << writer.written() << " log records\n";
  return kExitOk;
}

/// What the robot reads besides its file and the model: the follower's HQP stack.
void readStack(const RobotArguments&, programs::RobotConfig& config, const Model& model) {
  config.control.stack = loadStackSettings(config.stack, model);
}

int runRobot(const RobotArguments& arguments) {
  return programs::runProgram("robot", arguments, programs::loadRobotConfig, readStack, runRobotLoop);
}

}  // namespace

Subcommand addRobotCommand(CLI::App& parent) {
  CLI::App* app = parent.add_subcommand("robot", "Run the robot: follower arm, base, link, HQP and supervisor");
  auto arguments = std::make_shared<RobotArguments>();
  app->add_option("--config", arguments->config, "the robot's YAML file (config/hil/robot.yaml, config/templates)")
      ->required()
      ->check(CLI::ExistingFile);
  app->add_option("--out", arguments->out, "folder for the telemetry and the summary (created)")->capture_default_str();
  app->add_option("--time-scale", arguments->time_scale, "overrides time.time_scale (the same in all three programs)")
      ->check(CLI::Range(1e-3, 1.0));
  app->add_option("--realtime", arguments->realtime, "required | best-effort: overrides realtime.policy")
      ->transform(oneOf(realtimePolicyNames()));
  return {app, [arguments] { return runRobot(*arguments); }};
}

}  // namespace teleloco::cli
