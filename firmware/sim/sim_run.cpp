#include "firmware/sim/sim_run.h"

#include <chrono>
#include <filesystem>

#include "control/hqp/stack_config.h"
#include "control/model/kinematics.h"
#include "control/model/model_builder.h"
#include "control/model/urdf_loader.h"
#include "firmware/subcommand.h"
#include "hal/linux/realtime_clock.h"

namespace teleloco::simrun {
namespace {

using cli::kExitBadInput;
using cli::kExitModelError;

exec::TeleopSettings teleopSettings(const SimOptions& options, const Model& model,
                                    const sim::SceneLayout& layout) {
  exec::TeleopSettings t = sceneSettings(model, layout, options.interface, options.manipulability);
  t.station.initial_mode = options.initial_mode;
  try {
    t.robot.stack = loadStackSettings(options.stack_config, model);
  } catch (const ConfigError& e) {
    throw StartupError(e.what(), kExitBadInput);
  }
  return t;
}

}  // namespace

SimRun::SimRun(const SimOptions& options) : options_(options) {
  try {
    model_ = std::make_unique<Model>(loadUrdfModel(options.urdf));
  } catch (const ModelError& e) {
    throw StartupError(e.what(), kExitModelError);
  }
  ExperimentOptions experiment;
  experiment.experiment = options.experiment;
  experiment.interface = options.interface;
  experiment.seed = options.seed;
  experiment.time_limit = options.time_limit;
  experiment.length = options.length;
  const exec::TeleopSettings settings =
      teleopSettings(options, *model_, ExperimentRig::layoutFor(experiment));
  const bool arm = options.interface == exec::OperatorInterface::kArm;

  std::error_code error;
  std::filesystem::create_directories(options.out, error);
  if (error) throw StartupError(options.out + ": cannot create the output folder: " + error.message(), kExitBadInput);
  try {
    rig_ = std::make_unique<ExperimentRig>(*model_, experiment, settings);
  } catch (const std::invalid_argument& e) {
    throw StartupError(std::string("world: ") + e.what(), kExitBadInput);
  }
  if (!arm) station_keys_ = std::make_unique<sim::SimKeyboard>();
  clock_ = std::make_unique<sim::SimClock>(rig_->experiment());
  executive_clock_ = clock_.get();
  if (options.realtime) {
    paced_clock_ = std::make_unique<sim::PacedClock>(*clock_, wall_clock_);
    executive_clock_ = paced_clock_.get();
  }
  follower_plant_ = std::make_unique<sim::WorldArmPlant>(rig_->world(), *model_, sim::ArmSide::kFollower);
  follower_ = std::make_unique<sim::SimArm>(*follower_plant_, sim::ArmSide::kFollower, *clock_);
  if (arm) {
    leader_plant_ = std::make_unique<sim::WorldArmPlant>(rig_->world(), *model_, sim::ArmSide::kLeader);
    leader_ = std::make_unique<sim::SimArm>(*leader_plant_, sim::ArmSide::kLeader, *clock_);
  }
  base_ = std::make_unique<sim::SimBase>(rig_->world(), *clock_);
  link_ = std::make_unique<sim::LoopbackLink>(options.link_latency);
  ring_ = std::make_unique<exec::TelemetryRing>();
  try {
    writer_ = std::make_unique<exec::CsvLogWriter>(logPath(), *ring_);
    exec::StationDevices station{link_->station(), arm ? rig_->keys() : station_keys_.get(), rig_->mouse(),
                                 leader_.get()};
    exec::RobotDevices robot{*follower_, *base_, link_->robot()};
    station_ = std::make_unique<exec::StationSystem>(*model_, settings.station, station);
    robot_ = std::make_unique<exec::RobotSystem>(*model_, settings.robot, robot, *ring_, &rig_->experiment());
    station_executive_ = std::make_unique<StationExecutive>(*executive_clock_, *station_, exec::StationSystem::frameTable(),
                                                            hal::kMillisecond, &hal::monotonicNow);
    robot_executive_ = std::make_unique<RobotExecutive>(*executive_clock_, *robot_, exec::RobotSystem::frameTable(),
                                                        hal::kMillisecond, &hal::monotonicNow);
  } catch (const std::exception& e) {
    throw StartupError(e.what(), kExitBadInput);
  }
  // Lockstep: waiting for the log writer costs no simulated time, so no record is dropped. Paced
  // to the wall clock, the loop must never wait on the writer: a full ring drops (and counts).
  robot_->setWaitForTelemetry(!options.realtime);
}

SimRun::~SimRun() {
  if (writer_) writer_->stop();
}

void SimRun::start() {
  try {
    station_->start();
    robot_->start();
  } catch (const std::exception& e) {
    throw StartupError(e.what(), kExitBadInput);
  }
  writer_->start();
  restartPacing();
  started_ = true;
}

void SimRun::restartPacing() {
  if (paced_clock_) paced_clock_->anchor();
  wall_start_ = std::chrono::steady_clock::now();
}

SimSummary SimRun::runToEnd() {
  if (!started_) start();
  const double limit = rig_->timeLimit();
  const auto max_ticks = static_cast<std::uint64_t>(limit * 1000.0) + 1;
  std::uint64_t late = 0;
  const std::uint64_t ticks = exec::runOnDeadlines(*executive_clock_, hal::kMillisecond, max_ticks, *this, late);
  const auto wall_end = std::chrono::steady_clock::now();
  robot_->stop();
  station_->stop();
  writer_->stop();
  SimSummary summary;
  summary.sim_seconds = hal::toSeconds(clock_->now());
  summary.wall_seconds = std::chrono::duration<double>(wall_end - wall_start_).count();
  summary.ticks = ticks;
  summary.records = writer_->written();
  return summary;
}

}  // namespace teleloco::simrun
