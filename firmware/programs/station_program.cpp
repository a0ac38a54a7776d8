// `teleloco station --config FILE`: the operator's station — the leader arm over the arm protocol
// or the 3D mouse over evdev, the keys, the mode manager, the leader's controller, the link to the
// robot; its own executive. A thread outside the loop shows the operator the state of the robot
// on a terminal status line and logs it to CSV.

#include <CLI/CLI.hpp>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

#include "control/model/model.h"
#include "firmware/executive/executive.h"
#include "firmware/executive/timing_report.h"
#include "firmware/option_names.h"
#include "firmware/programs/program_commands.h"
#include "firmware/programs/program_config.h"
#include "firmware/programs/program_run.h"
#include "firmware/programs/stop_signal.h"
#include "firmware/programs/arm_paced_loop.h"
#include "firmware/teleop/robot_faults.h"
#include "firmware/teleop/station_system.h"
#include "hal/linux/evdev_input.h"
#include "hal/linux/latest_value.h"
#include "hal/linux/realtime_clock.h"
#include "hal/linux/thread_name.h"

namespace teleloco::cli {
namespace {

struct StationArguments {
  std::string config;
  std::string out = ".";
  double time_scale = 0.0;  ///< overrides the file's when > 0
  std::optional<exec::OperatorInterface> interface;  ///< overrides the file's
  std::optional<hal::RealtimePolicy> realtime;       ///< overrides the file's realtime.policy
};

/// What the status thread shows, copied out of the loop after every tick (lock-free).
struct StationSnapshot {
  hal::Nanoseconds time = 0;
  hal::LinkState state = hal::LinkState::kAwaitingEngage;
  std::uint32_t epoch = 0;
  bool engage_pending = false;
  std::uint32_t station_faults = 0;
  hal::LinkStatus robot{};
  hal::LinkQuality quality{};
  hal::Nanoseconds status_age = 0;  ///< since the newest status from the robot
};

const char* stateName(hal::LinkState state) {
  switch (state) {
    case hal::LinkState::kLive: return "LIVE";
    case hal::LinkState::kHolding: return "HOLDING";
    case hal::LinkState::kLost: return "LOST (safe state)";
    case hal::LinkState::kAwaitingEngage: return "WAITING: press engage";
  }
  return "?";
}

/// The loop as the deadline runner sees it: a tick of the station's executive, then the snapshot.
struct StationTicker {
  exec::Executive<exec::StationSystem, exec::StationSystem::kTasks>& executive;
  exec::StationSystem& station;
  hal::LinkEnd<hal::LinkCommand, hal::LinkStatus>& link;
  const hal::Clock& clock;
  programs::StopCondition& stop;
  hal::LatestValue<StationSnapshot>& published;

  void tick() {
    executive.tick();
    StationSnapshot s;
    s.time = clock.now();
    s.state = station.operatorState();
    s.epoch = station.epoch();
    s.engage_pending = station.engagePending();
    s.station_faults = station.faults();
    s.robot = station.robotStatus();
    s.quality = link.quality();
    s.status_age = station.statusAge(s.time);
    published.publish(s);
  }
  bool finished() const { return stop.finished(); }
  void idle() {}
  void woke(hal::Nanoseconds lateness) { executive.recordWake(lateness); }
  void recordWake(hal::Nanoseconds lateness) { executive.recordWake(lateness); }
};

/// Not real-time: every 100 ms a CSV line, every 200 ms the terminal line.
void showStatus(hal::LatestValue<StationSnapshot>& published, const std::atomic<bool>& done, const std::string& log,
                bool status_line) {
  hal::nameThisThread("tl-status");
  std::ofstream csv(log);
  csv << "time,state,epoch,engage_pending,station_faults,robot_state,robot_epoch,robot_faults,robot_control_mode,"
         "hqp_status,round_trip,success_rate,status_age\n";
  const bool terminal = status_line && ::isatty(STDERR_FILENO) == 1;
  StationSnapshot s;
  for (int k = 0; !done.load(); ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (!published.take(s) && k > 0) continue;
    csv << hal::toSeconds(s.time) << ',' << int(s.state) << ',' << s.epoch << ',' << int(s.engage_pending) << ','
        << s.station_faults << ',' << int(s.robot.robot_state) << ',' << s.robot.epoch << ',' << s.robot.faults << ','
        << int(s.robot.control_mode) << ',' << int(s.robot.hqp_status) << ',' << s.quality.round_trip << ','
        << s.quality.success_rate << ',' << hal::toSeconds(s.status_age) << '\n';
    if (terminal && k % 2 == 0) {
      std::fprintf(stderr, "\r\033[K[station] %-22s epoch %u  robot: %s, %s, faults 0x%x%s  rtt %.1f ms  link %3.0f %%",
                   stateName(s.state), s.epoch, stateName(s.robot.robot_state),
                   s.robot.control_mode == 1 ? "manipulation" : "locomotion", s.robot.faults,
                   (s.robot.faults & exec::kFaultNeedsPerson) != 0 ? " NEEDS A PERSON (the robot's output says why)"
                   : (s.robot.faults & exec::kRecoverableFaults) != 0 ? " (engage to recover)"
                                                                       : "",
                   1e3 * s.quality.round_trip, 100.0 * double(s.quality.success_rate));
    }
  }
  if (terminal) std::fprintf(stderr, "\n");
}

/// The devices and the loop, once the configuration and the model are read.
int runStationLoop(const StationArguments& arguments, const programs::StationConfig& config, const Model& model) {
  hal::RealtimeReport realtime = programs::prepareRealtime("station", config.realtime);
  hal::ScaledClock clock(config.time.time_scale);
  const bool arm = config.control.interface == exec::OperatorInterface::kArm;
  std::unique_ptr<hal::UdpArm> leader;
  std::unique_ptr<hal::EvdevMouse> mouse;
  if (arm) {
    leader = std::make_unique<hal::UdpArm>(config.leader, clock);
  } else {
    mouse = std::make_unique<hal::EvdevMouse>(config.mouse, &clock);
  }
  std::unique_ptr<hal::EvdevKeyboard> keys;
  if (config.keyboard) keys = std::make_unique<hal::EvdevKeyboard>(config.keys, &clock);
  // Without a keyboard, SIGUSR1 is the engage key (a remote button, a script): no other key.
  programs::SignalEngageKey signal_engage(clock);
  hal::Keyboard* keyboard = keys ? static_cast<hal::Keyboard*>(keys.get()) : &signal_engage;
  hal::UdpStationLink link(config.link, clock);
  exec::StationSystem station(model, config.control,
                              exec::StationDevices{link, keyboard, mouse.get(), leader.get()});
  exec::Executive<exec::StationSystem, exec::StationSystem::kTasks> executive(
      clock, station, exec::StationSystem::frameTable(), hal::kMillisecond, &hal::monotonicNow);
  programs::StopCondition stop(clock, config.duration);
  hal::LatestValue<StationSnapshot> published;
  std::atomic<bool> done{false};
  // The status thread before the bring-up and the scheduling after it, as the robot's
  // (robot_program.cpp); the thread is joined however this function leaves (a bring-up that
  // throws included).
  struct StatusThread {
    std::atomic<bool>& done;
    std::thread thread;
    ~StatusThread() {
      done = true;
      if (thread.joinable()) thread.join();
    }
  } status{done, std::thread(showStatus, std::ref(published), std::cref(done), arguments.out + "/" + config.log,
                             config.status_line)};
  std::cerr << "teleloco station: bringing up the " << (arm ? "leader arm" : "3D mouse") << ", the keys and the link\n";
  station.start();
  programs::enterRealtimeLoop("station", config.realtime, realtime);
  StationTicker ticker{executive, station, link, clock, stop, published};
  std::uint64_t late = 0, ticks = 0;
  if (leader) {  // the leader arm paces the loop, as the follower paces the robot's
    const programs::PacedRun run =
        programs::runPacedByArm(ticker, *leader, config.time.time_scale, [&] { return ticker.finished(); }, [&] {
          if (!station.recoveryWanted()) return;
          const char* why = "";
          std::cerr << "teleloco station: recovering the leader arm on the operator's engage\n";
          if (station.recover(clock.now(), why)) {
            std::cerr << "teleloco station: the leader arm is back in torque control\n";
          } else {
            std::cerr << "teleloco station: the leader arm would not come back: " << why << '\n';
          }
        });
    ticks = run.ticks;
    late = run.unpaced;
  } else {
    ticks = exec::runOnDeadlines(clock, hal::kMillisecond, UINT64_MAX, ticker, late);
  }
  station.stop();  // the leader's output safe first, then the files
  done = true;
  status.thread.join();
  nlohmann::json summary = {{"ticks", ticks},
                            {"stale_timeout_s", hal::toSeconds(config.control.stale_timeout)},
                            {"late_ticks", late},
                            {"faults_seen", station.faultsSeen()},
                            {"link_received", link.counters().received},
                            {"timing", exec::toJson(executive.loopTiming())}};
  if (leader) {
    summary["leader_link_lost"] = leader->counters().link_lost;
    summary["leader_longest_gap_s"] = hal::toSeconds(leader->counters().longest_gap);
  }
  std::ofstream(arguments.out + "/station-summary.json") << summary.dump(2) << '\n';
  std::cerr << "teleloco station: " << exec::summaryLine("wake-up latency", executive.loopTiming().wake) << "\n"
            << "teleloco station: " << exec::summaryLine("tick", executive.loopTiming().execution) << '\n';
  std::cerr << "teleloco station: stopped" << (programs::stopSignal() ? " by a signal" : "") << " after " << ticks
            << " ticks (" << late << " late), faults seen 0x" << std::hex << station.faultsSeen() << std::dec
            << '\n';
  return kExitOk;
}

/// --interface over the file's.
void overrideInterface(const StationArguments& arguments, programs::StationConfig& config, const Model&) {
  if (arguments.interface) config.control.interface = *arguments.interface;
}

int runStation(const StationArguments& arguments) {
  return programs::runProgram("station", arguments, programs::loadStationConfig, overrideInterface, runStationLoop);
}

}  // namespace

Subcommand addStationCommand(CLI::App& parent) {
  CLI::App* app =
      parent.add_subcommand("station", "Run the operator's station: leader arm or 3D mouse, keys, link to the robot");
  auto arguments = std::make_shared<StationArguments>();
  app->add_option("--config", arguments->config, "the station's YAML file (config/hil/station.yaml, config/templates)")
      ->required()
      ->check(CLI::ExistingFile);
  app->add_option("--out", arguments->out, "folder for the station's log (created)")->capture_default_str();
  app->add_option("--time-scale", arguments->time_scale, "overrides time.time_scale (the same in all three programs)")
      ->check(CLI::Range(1e-3, 1.0));
  app->add_option("--interface", arguments->interface, "arm | mouse: overrides the file's interface")
      ->transform(oneOf(interfaceNames()));
  app->add_option("--realtime", arguments->realtime, "required | best-effort: overrides realtime.policy")
      ->transform(oneOf(realtimePolicyNames()));
  return {app, [arguments] { return runStation(*arguments); }};
}

}  // namespace teleloco::cli
