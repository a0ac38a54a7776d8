// `teleloco world --config FILE [--experiment ...] [--interface ...] [--manipulability on|off]
// [--seed N] [--out DIR]`: the hardware of a hardware-in-the-loop run — the ODE world of one of
// the paper's experiments with the synthetic operator and the referee (the same ExperimentRig
// `teleloco sim` builds), behind the real protocols: both arms served over the arm protocol, the
// four drives on the CAN interface, the 3D mouse and the keyboard through uinput. It waits for the
// controllers to take torque control, runs the experiment on its clock, writes metrics.json, then
// world.csv (the truth at 100 Hz) and the plots of teleloco sim, and exits; the controllers are
// stopped by whoever started them (toolchain/hil-run.sh).

#include <CLI/CLI.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stop_token>
#include <thread>

#include "control/model/model.h"
#include "firmware/option_names.h"
#include "firmware/programs/program_commands.h"
#include "firmware/programs/program_config.h"
#include "firmware/programs/program_run.h"
#include "firmware/programs/stop_signal.h"
#include "firmware/sim/experiment_rig.h"
#include "firmware/sim/sim_report.h"
#include "firmware/telemetry/spsc_ring.h"
#include "hal/linux/realtime_clock.h"
#include "hal/linux/can_transports.h"
#include "sim_hal/devices/world_arm_plant.h"

namespace teleloco::cli {
namespace {

struct WorldArguments {
  std::string config;
  simrun::ExperimentOptions experiment;
  bool manipulability = true;
  std::string out = "teleloco-world";
  double time_scale = 0.0;  ///< overrides the file's when > 0
  bool linger = false;      ///< after the experiment, hold the arms until a signal
  simrun::TrialLength length{-1.0, -1.0, -1.0};  ///< overrides the file's where ≥ 0
};

/// The operator's hands on the real input devices: the simulated mouse and keys the experiment
/// writes are played into the uinput devices the station reads.
class InputForwarder {
 public:
  InputForwarder(const programs::WorldConfig& config, bool mouse) : keys_(config.keys), codes_(config.keys.keys) {
    if (mouse) {
      mouse_.emplace(config.mouse);
      feeder_.emplace(*mouse_);
    }
  }
  void forward(sim::SimMouse* mouse, sim::SimKeyboard* keys, hal::Nanoseconds now) {
    if (feeder_ && mouse) {
      hal::MouseState m;
      if (mouse->read(m) == hal::Status::kOk) feeder_->set(m.axes, m.buttons);
      feeder_->tick(now);
    }
    if (keys) {
      hal::KeyState k;
      if (keys->read(k) == hal::Status::kOk && k.held != held_) {
        for (std::size_t i = 0; i < codes_.size(); ++i) {
          const bool down = ((k.held >> i) & 1u) != 0;
          if (down != (((held_ >> i) & 1u) != 0)) keys_.press(codes_[i], down);
        }
        held_ = k.held;
      }
    }
  }

 private:
  std::optional<sim::UinputMouse> mouse_;
  std::optional<sim::SpaceMouseFeeder> feeder_;
  sim::UinputKeyboard keys_;
  std::array<std::uint16_t, hal::kKeyCount> codes_;
  std::uint8_t held_ = 0;
};

/// What the world saw of the controllers, on its own clock [s] (-1: not seen): the raw material
/// of the fault table (README) — e.g. a killed robot: its last command, then the arm's reflex and
/// the drives' heartbeat timeout.
class WorldEvents {
 public:
  void observe(double t, const sim::ArmServer& follower, const sim::ArmServer* leader, const sim::Cia402Drives& drives) {
    if (follower.counters().fresh_commands != follower_fresh_) {
      follower_fresh_ = follower.counters().fresh_commands;
      last_follower_command_ = t;
    }
    if (leader && leader->counters().fresh_commands != leader_fresh_) {
      leader_fresh_ = leader->counters().fresh_commands;
      last_leader_command_ = t;
    }
    if (follower_reflex_ < 0 && follower.counters().reflexes > 0) follower_reflex_ = t;
    // Out of torque control by either way: a reflex, or its controller's TCP connection closed
    // (a killed process's socket is closed by its kernel at once) — the arm then holds itself.
    const bool torque = follower.mode() == armwire::ArmMode::kTorque;
    if (follower_torque_ && !torque && follower_released_ < 0) follower_released_ = t;
    if (follower_released_ >= 0 && torque && follower_back_ < 0) follower_back_ = t;  // recovered
    follower_torque_ = follower_torque_ || torque;
    if (leader && leader_reflex_ < 0 && leader->counters().reflexes > 0) leader_reflex_ = t;
    std::uint64_t timeouts = 0, quick_stops = 0;
    bool turning = false;
    for (int w = 0; w < sim::Cia402Drives::kWheels; ++w) {
      timeouts += drives.counters(w).heartbeat_timeouts;
      quick_stops += drives.counters(w).quick_stops;
      turning = turning || std::abs(drives.commandedSpeed(w)) > 1e-3;
    }
    if (heartbeat_timeout_ < 0 && timeouts > 0) heartbeat_timeout_ = t;
    if (quick_stop_ < 0 && quick_stops > 0) quick_stop_ = t;
    if (emcy_ >= 0 && wheels_stopped_ < 0 && !turning) wheels_stopped_ = t;
  }
  void emcyRaised(double t) { emcy_ = t; }
  /// Since when the follower has been out of torque control after the controller had it [s], or
  /// -1: once the robot took it back (a recovery at the operator's engage), -1 again.
  double followerOutSince() const { return follower_back_ < 0 ? follower_released_ : -1.0; }
  nlohmann::json json() const {
    return {{"last_follower_command", last_follower_command_}, {"last_leader_command", last_leader_command_},
            {"follower_reflex", follower_reflex_},             {"leader_reflex", leader_reflex_},
            {"follower_released", follower_released_},         {"follower_back", follower_back_},
            {"drive_heartbeat_timeout", heartbeat_timeout_},    {"drive_quick_stop", quick_stop_},
            {"emcy_raised", emcy_},                             {"wheels_stopped_after_emcy", wheels_stopped_}};
  }

 private:
  std::uint64_t follower_fresh_ = 0, leader_fresh_ = 0;
  double last_follower_command_ = -1, last_leader_command_ = -1, follower_reflex_ = -1, leader_reflex_ = -1;
  double heartbeat_timeout_ = -1, quick_stop_ = -1, emcy_ = -1, wheels_stopped_ = -1, follower_released_ = -1;
  double follower_back_ = -1;
  bool follower_torque_ = false;
};

/// How long after its follower arm left torque control, not taken back, the experiment ends [s]:
/// long enough for the fault table to watch the arm hold itself (2 s), the drives and the station
/// react, and an operator's engage recover it (HIL_ENGAGE_AFTER); a run that waited for its time
/// limit instead (60 s and more) would only make a stalled attempt cost.
constexpr double kGivenUpEnds = 8.0;

/// The EMCY error code the world raises on SIGUSR1: an over-current (CiA 301's 0x2310).
constexpr std::uint16_t kInjectedEmcy = 0x2310;

/// Something the world's loop has to tell a person, and toolchain/hil-run.sh, which waits for
/// "the experiment starts": recorded in the tick, printed by the NoticePrinter.
struct WorldNotice {
  enum Kind : std::uint8_t { kExperimentStarts, kEmcyRaised, kFollowerGivenUp, kExperimentDone };
  Kind kind = kExperimentStarts;
  double experiment_seconds = 0.0;  ///< kExperimentDone: the experiment's time [s]
  double wall_seconds = 0.0;        ///< kExperimentDone: wall time since the loop began [s]
  std::uint64_t late = 0;           ///< kExperimentDone: late ticks
};

/// Prints the loop's notices on stderr from a thread of its own, in their order and within about
/// kPeriod of the tick that recorded them, so that a slow stderr (a terminal, a full pipe) never
/// holds up a tick. What is left is printed by finish(), or by the destructor.
class NoticePrinter {
 public:
  static constexpr std::chrono::milliseconds kPeriod{20};

  /// experiment: its metrics are read for kExperimentDone only. The loop tells that after its
  /// last experiment.step() and never steps it again, so the two threads only ever read it.
  NoticePrinter(const simrun::SimExperiment& experiment, bool linger)
      : experiment_(experiment), linger_(linger), thread_([this](std::stop_token stop) { run(stop); }) {}

  /// The loop's side: wait-free, no allocation. A notice that finds the ring full is not printed
  /// (64 of them within kPeriod: only a flood of SIGUSR1 does that).
  void tell(const WorldNotice& notice) { (void)ring_.push(notice); }

  /// Prints what is left and stops the thread; idempotent.
  void finish() {
    thread_.request_stop();
    if (thread_.joinable()) thread_.join();
  }

 private:
  void run(const std::stop_token& stop) {
    while (!stop.stop_requested()) {
      std::this_thread::sleep_for(kPeriod);
      printPending();
    }
    printPending();
  }
  void printPending() {
    WorldNotice n;
    while (ring_.pop(n)) print(n);
  }
  void print(const WorldNotice& n) const {
    switch (n.kind) {
      case WorldNotice::kExperimentStarts:
        std::cerr << "teleloco world: the controllers have the arms: the experiment starts\n";
        break;
      case WorldNotice::kEmcyRaised:
        std::cerr << "teleloco world: EMCY 0x" << std::hex << kInjectedEmcy << std::dec
                  << " raised on the first drive\n";
        break;
      case WorldNotice::kFollowerGivenUp:
        std::cerr << "teleloco world: the follower arm left torque control " << kGivenUpEnds
                  << " s ago and was not taken back: the experiment ends, not completed\n";
        break;
      case WorldNotice::kExperimentDone:
        std::cerr << "teleloco world: done after " << n.experiment_seconds << " s of experiment (" << n.wall_seconds
                  << " s wall, " << n.late << " late ticks): " << simrun::experimentMetrics(experiment_).dump()
                  << "\n";
        if (linger_) std::cerr << "teleloco world: holding the arms until SIGINT / SIGTERM\n";
        break;
    }
  }

  const simrun::SimExperiment& experiment_;
  const bool linger_;
  exec::SpscRing<WorldNotice, 64> ring_;
  std::jthread thread_;  // last: it starts once the rest is built, and is joined first
};

nlohmann::json armJson(const sim::ArmServer& server) {
  const sim::ArmServerCounters& c = server.counters();
  return {{"torque_cycles", c.torque_cycles}, {"missed_commands", c.missed_commands}, {"reflexes", c.reflexes},
          {"clipped", c.clipped},           {"states_sent", c.states_sent},         {"mode", int(server.mode())}};
}

/// What the world's loop counted, for metrics.json.
struct WorldLoopCounts {
  std::uint64_t ticks = 0;  ///< experiment ticks (physics steps of 1 ms)
  std::uint64_t late = 0;   ///< loop rounds that started past their deadline
  /// The longest time between two rounds of arm states, in the programs' time: a stall of the
  /// world (its machine's) that reaches the controllers' stale timeout makes them fault, rightly.
  hal::Nanoseconds longest_gap = 0;
  hal::Nanoseconds longest_gap_end = 0;  ///< when the longest gap ended (the programs' time)
  /// The longest round of the loop's own work (commands, physics, states; no sleep): a gap much
  /// longer than it was the machine's, not the world's.
  hal::Nanoseconds longest_round = 0;
  double wall = 0.0;        ///< wall time since the loop began [s]
  bool timed_out = false;   ///< the controllers did not take the arms within connect_timeout
};

void writeMetrics(const WorldArguments& arguments, const simrun::ExperimentOptions& options,
                  const programs::WorldConfig& config, const simrun::SimExperiment& experiment,
                  const sim::ArmServer& follower, const sim::ArmServer* leader, const WorldEvents& events,
                  const WorldLoopCounts& counts) {
  nlohmann::json j;
  j["experiment"] = simrun::toString(options.experiment);
  j["interface"] = simrun::toString(options.interface);
  j["manipulability"] = arguments.manipulability;
  j["seed"] = options.seed;
  j["metrics"] = simrun::experimentMetrics(experiment);
  j["trial"] = {{"path_turns", options.length.path_turns},
                {"target_seconds", options.length.target_seconds},
                {"approach_scale", options.length.approach_scale}};
  j["time_scale"] = config.time.time_scale;
  j["sim_seconds"] = experiment.time();
  j["wall_seconds"] = counts.wall;
  j["ticks"] = counts.ticks;
  j["late_ticks"] = counts.late;
  j["longest_gap_s"] = hal::toSeconds(counts.longest_gap);
  j["longest_gap_end_s"] = hal::toSeconds(counts.longest_gap_end);
  j["longest_round_s"] = hal::toSeconds(counts.longest_round);
  j["follower_arm"] = armJson(follower);
  if (leader) j["leader_arm"] = armJson(*leader);
  j["stopped_by_signal"] = programs::stopRequested();
  j["connect_timed_out"] = counts.timed_out;
  j["events"] = events.json();
  // Written whole, then renamed: a reader never sees half a file.
  const std::string path = arguments.out + "/metrics.json";
  std::ofstream(path + ".tmp") << j.dump(2) << '\n';
  std::error_code error;
  std::filesystem::rename(path + ".tmp", path, error);
}

/// The world, the devices and the loop, once the configuration and the model are read.
int runWorldLoop(const WorldArguments& arguments, const programs::WorldConfig& config, const Model& model) {
  simrun::ExperimentOptions options = arguments.experiment;
  options.length.path_turns = arguments.length.path_turns >= 0.0 ? arguments.length.path_turns : config.path_turns;
  options.length.target_seconds =
      arguments.length.target_seconds >= 0.0 ? arguments.length.target_seconds : config.target_seconds;
  options.length.approach_scale =
      arguments.length.approach_scale >= 0.0 ? arguments.length.approach_scale : config.approach_scale;
  const bool arm = options.interface == exec::OperatorInterface::kArm;
  const exec::TeleopSettings settings = simrun::sceneSettings(
      model, simrun::ExperimentRig::layoutFor(options), options.interface, arguments.manipulability);
  simrun::ExperimentRig rig(model, options, settings);
  sim::World& world = rig.world();
  simrun::SimExperiment& experiment = rig.experiment();
  if (rig.mouse()) (void)(rig.mouse()->configure() == hal::Status::kOk && rig.mouse()->activate() == hal::Status::kOk);
  if (rig.keys()) (void)(rig.keys()->configure() == hal::Status::kOk && rig.keys()->activate() == hal::Status::kOk);

  sim::WorldArmPlant follower_plant(world, model, sim::ArmSide::kFollower);
  sim::ArmServer follower(config.follower_arm, follower_plant);
  std::optional<sim::WorldArmPlant> leader_plant;
  std::optional<sim::ArmServer> leader;
  if (arm) {
    leader_plant.emplace(world, model, sim::ArmSide::kLeader);
    leader.emplace(config.leader_arm, *leader_plant);
  }
  const std::unique_ptr<can::Transport> bus = can::openTransport(config.can_interface);
  sim::WorldWheels wheels(world);
  sim::Cia402Drives drives(*bus, wheels, config.drives);
  if (!arm && !config.uinput) throw std::invalid_argument("the mouse interface needs uinput (uinput: true)");
  std::optional<InputForwarder> inputs;
  if (config.uinput) inputs.emplace(config, !arm);

  hal::ScaledClock clock(config.time.time_scale);
  const int substeps = static_cast<int>(hal::kMillisecond / experiment.stepSize());
  std::cerr << "teleloco world: " << simrun::toString(options.experiment) << " with the "
            << simrun::toString(options.interface) << " interface, seed " << options.seed
            << "; serving the follower arm on TCP " << follower.tcpPort()
            << (arm ? ", the leader on TCP " + std::to_string(leader->tcpPort()) : std::string())
            << ", the drives on " << config.can_interface << "\n";

  // Until both arms are in torque control the world stands still (no physics step: the
  // experiment's time starts with the operator's), serving states and the drives' bring-up.
  auto controlled = [&] {
    return follower.mode() == armwire::ArmMode::kTorque && (!arm || leader->mode() == armwire::ArmMode::kTorque);
  };
  const auto wall_start = std::chrono::steady_clock::now();
  hal::Nanoseconds deadline = clock.now();
  bool running = false;
  WorldLoopCounts counts;
  hal::Nanoseconds last_states = -1;
  // After the experiment the world goes on (physics only, the operator's hands off) until it is
  // told to stop, so the controllers are stopped first and never see their hardware vanish.
  bool done = false;
  WorldEvents events;
  NoticePrinter notices(experiment, arguments.linger);
  while (!programs::stopRequested()) {
    const hal::Nanoseconds round_start = clock.now();
    follower.applyCommands();
    if (leader) leader->applyCommands();
    if (!running && controlled()) {
      running = true;
      notices.tell({WorldNotice::kExperimentStarts});
    }
    if (running && !done) {
      for (int i = 0; i < substeps; ++i) experiment.step();
      if (inputs) inputs->forward(rig.mouse(), rig.keys(), clock.now());
      ++counts.ticks;
    } else if (done) {
      for (int i = 0; i < substeps; ++i) world.step();
    } else if (hal::toSeconds(clock.now()) > config.connect_timeout) {  // its time: the bring-ups scale too
      counts.timed_out = true;
      break;
    }
    if (programs::takeUserSignal()) {
      drives.raiseFault(0, kInjectedEmcy);  // on the front-left drive
      events.emcyRaised(hal::toSeconds(clock.now()));
      notices.tell({WorldNotice::kEmcyRaised});
    }
    drives.step(clock.now());
    events.observe(hal::toSeconds(clock.now()), follower, leader ? &*leader : nullptr, drives);
    const hal::Nanoseconds states_sent = clock.now();
    follower.sendState(states_sent);
    if (leader) leader->sendState(states_sent);
    // While the controllers have the arms (the bring-ups before wait on TCP, as they may).
    if (running && !done) {
      if (last_states >= 0 && states_sent - last_states > counts.longest_gap) {
        counts.longest_gap = states_sent - last_states;
        counts.longest_gap_end = states_sent;
      }
      counts.longest_round = std::max(counts.longest_round, clock.now() - round_start);
    }
    last_states = states_sent;
    const double released = events.followerOutSince();
    const bool given_up = released >= 0 && hal::toSeconds(clock.now()) - released >= kGivenUpEnds;
    if (running && !done && (experiment.finished() || given_up)) {
      done = true;
      if (given_up) notices.tell({WorldNotice::kFollowerGivenUp});
      counts.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
      writeMetrics(arguments, options, config, experiment, follower, leader ? &*leader : nullptr, events, counts);
      notices.tell({WorldNotice::kExperimentDone, experiment.time(), counts.wall, counts.late});
      if (!arguments.linger) break;
    }
    deadline += hal::kMillisecond;
    if (clock.now() > deadline) ++counts.late;
    clock.sleepUntil(deadline);
  }
  notices.finish();
  {  // at exit too: the events after the experiment (a fault injected late) are in it
    if (!done) counts.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    writeMetrics(arguments, options, config, experiment, follower, leader ? &*leader : nullptr, events, counts);
  }
  // The ground truth at 100 Hz and the plots of teleloco sim from it, after the loop.
  std::string problem = experiment.truthTrace().writeCsv(arguments.out + "/world.csv");
  if (problem.empty()) problem = simrun::drawPlots(arguments.out, "world.csv", options.experiment, rig.layout(), false);
  if (!problem.empty()) std::cerr << "teleloco world: plots not drawn: " << problem << '\n';
  if (counts.timed_out) {
    std::cerr << "teleloco world: the controllers did not take the arms within " << config.connect_timeout
              << " s\n";
    return kExitDeviceError;
  }
  return kExitOk;
}

int runWorld(const WorldArguments& arguments) {
  return programs::runProgram("world", arguments, programs::loadWorldConfig, nullptr, runWorldLoop);
}
}  // namespace

Subcommand addWorldCommand(CLI::App& parent) {
  CLI::App* app = parent.add_subcommand(
      "world", "Serve the hardware of a HIL run: the ODE world behind the arm protocol, CAN and uinput");
  auto arguments = std::make_shared<WorldArguments>();
  simrun::ExperimentOptions& o = arguments->experiment;
  app->add_option("--config", arguments->config, "the world's YAML file (config/hil/world.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  app->add_option("--experiment", o.experiment, "path-tracking | target-selection")
      ->transform(oneOf(experimentNames()));
  app->add_option("--interface", o.interface, "arm | mouse")
      ->transform(oneOf(interfaceNames()));
  app->add_option("--manipulability", arguments->manipulability, "on | off: the eq. 15 task (as the robot runs it)")
      ->transform(oneOf(onOffNames()));
  app->add_option("--seed", o.seed, "the synthetic operator's seed");
  app->add_option("--time-limit", o.time_limit, "end after this much experiment time [s] (0: the experiment's own)")
      ->check(CLI::Range(0.0, 3600.0));
  app->add_option("--out", arguments->out, "output folder (created)")->capture_default_str();
  app->add_option("--time-scale", arguments->time_scale, "overrides time.time_scale (the same in all three programs)")
      ->check(CLI::Range(1e-3, 1.0));
  app->add_flag("--linger", arguments->linger,
                "after the experiment, keep serving the arms (holding) until SIGINT / SIGTERM");
  app->add_option("--path-turns", arguments->length.path_turns, "overrides experiment.path_turns, (0, 5]");
  app->add_option("--target-seconds", arguments->length.target_seconds, "overrides experiment.target_seconds, (0, 60]");
  app->add_option("--approach-scale", arguments->length.approach_scale, "overrides experiment.approach_scale, (0, 1]");
  return {app, [arguments] { return runWorld(*arguments); }};
}

}  // namespace teleloco::cli
