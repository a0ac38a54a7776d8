#pragma once
/// @file sim_run.h
/// The composition root of `teleloco sim`: builds every piece once at start-up — the model, the
/// follower stack from its YAML file, the ODE world of the chosen experiment's scene, the
/// simulated devices, the synthetic operator, the teleoperation system and its executive — and
/// runs it in lockstep. Start-up failures throw StartupError with a clear message before
/// anything runs.

#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "control/model/model.h"
#include "firmware/executive/executive.h"
#include "firmware/sim/experiment_rig.h"
#include "firmware/telemetry/csv_log_writer.h"
#include "firmware/teleop/robot_system.h"
#include "firmware/teleop/station_system.h"
#include "sim_hal/devices/loopback_link.h"
#include "sim_hal/devices/sim_arm.h"
#include "sim_hal/devices/world_arm_plant.h"
#include "sim_hal/devices/paced_clock.h"
#include "sim_hal/devices/sim_base.h"
#include "hal/linux/realtime_clock.h"

namespace teleloco::simrun {

struct SimOptions {
  Experiment experiment = Experiment::kPathTracking;
  exec::OperatorInterface interface = exec::OperatorInterface::kArm;
  bool manipulability = true;
  std::uint64_t seed = 1;
  std::string out = "teleloco-sim";     ///< output folder (created)
  std::string urdf;                      ///< the arm model (both arms)
  std::string stack_config;              ///< the follower's HQP stack (YAML)
  double time_limit = 0.0;               ///< [s]; 0: the experiment's own (240 s / 62 s)
  int link_latency = 1;                  ///< station ↔ robot link latency each way [ticks]
  bool realtime = false;                 ///< pace the run to the wall clock (1 s per s)
  TrialLength length{};                  ///< the paper's trials, or shorter variants
  /// The station's control mode at start-up (as a station's control.initial_mode).
  ControlMode initial_mode = ControlMode::kLocomotion;
};

class StartupError : public std::runtime_error {
 public:
  StartupError(const std::string& message, int exit_code)
      : std::runtime_error(message), exit_code_(exit_code) {}
  int exitCode() const { return exit_code_; }

 private:
  int exit_code_;
};

using RobotExecutive = exec::Executive<exec::RobotSystem, exec::RobotSystem::kTasks>;
using StationExecutive = exec::Executive<exec::StationSystem, exec::StationSystem::kTasks>;

struct SimSummary {
  double sim_seconds = 0.0;
  double wall_seconds = 0.0;
  std::uint64_t ticks = 0;
  std::size_t records = 0;
};

class SimRun {
 public:
  explicit SimRun(const SimOptions& options);
  ~SimRun();

  /// Starts the devices, the controllers and the log writer.
  void start();
  /// Paced to the wall clock: the first deadline is now (after set-up between start() and the
  /// loop, e.g. the real-time set-up, which would otherwise make the first ticks late).
  void restartPacing();
  /// Runs to the end (the referee is done, or the time limit), stops and flushes the log.
  SimSummary runToEnd();

  const SimOptions& options() const { return options_; }
  const Model& model() const { return *model_; }
  const sim::SceneLayout& layout() const { return rig_->layout(); }
  const SimExperiment& experiment() const { return rig_->experiment(); }
  const exec::RobotSystem& robot() const { return *robot_; }
  exec::RobotSystem& robot() { return *robot_; }
  const exec::StationSystem& station() const { return *station_; }
  exec::StationSystem& station() { return *station_; }
  const RobotExecutive& executive() const { return *robot_executive_; }
  RobotExecutive& executive() { return *robot_executive_; }
  const StationExecutive& stationExecutive() const { return *station_executive_; }
  StationExecutive& stationExecutive() { return *station_executive_; }
  sim::LoopbackLink& link() { return *link_; }

  /// One tick of both sides, in lockstep: the station's, then the robot's (the link between
  /// them delays by its latency either way).
  void tick() {
    station_executive_->tick();
    robot_executive_->tick();
  }
  bool finished() const { return robot_->finished(); }
  void idle() { robot_->idle(); }
  /// Paced to the wall clock, the lateness that counts is the wall clock's.
  void woke(hal::Nanoseconds lateness) {
    if (paced_clock_) lateness = paced_clock_->wallLateness();
    station_executive_->recordWake(lateness);
    robot_executive_->recordWake(lateness);
  }
  /// The executive's clock: the lockstep clock, or the paced one with options.realtime.
  hal::Clock& clock() { return *executive_clock_; }
  std::string logPath() const { return options_.out + "/log.csv"; }

 private:
  SimOptions options_;
  std::unique_ptr<Model> model_;
  std::unique_ptr<ExperimentRig> rig_;
  std::unique_ptr<sim::SimKeyboard> station_keys_;  ///< the mouse interface's engage key
  std::unique_ptr<sim::SimClock> clock_;
  hal::RealTimeClock wall_clock_;
  std::unique_ptr<sim::PacedClock> paced_clock_;
  hal::Clock* executive_clock_ = nullptr;
  std::unique_ptr<sim::WorldArmPlant> follower_plant_;
  std::unique_ptr<sim::WorldArmPlant> leader_plant_;
  std::unique_ptr<sim::SimArm> follower_;
  std::unique_ptr<sim::SimArm> leader_;
  std::unique_ptr<sim::SimBase> base_;
  std::unique_ptr<sim::LoopbackLink> link_;
  std::unique_ptr<exec::TelemetryRing> ring_;
  std::unique_ptr<exec::CsvLogWriter> writer_;
  std::unique_ptr<exec::StationSystem> station_;
  std::unique_ptr<exec::RobotSystem> robot_;
  std::unique_ptr<StationExecutive> station_executive_;
  std::unique_ptr<RobotExecutive> robot_executive_;
  std::chrono::steady_clock::time_point wall_start_{};
  bool started_ = false;
};


}  // namespace teleloco::simrun
