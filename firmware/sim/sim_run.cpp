#include "firmware/sim/sim_run.h"

#include <chrono>
#include <filesystem>

#include "control/hqp/stack_config.h"
#include "control/model/kinematics.h"
#include "control/model/model_builder.h"
#include "control/model/urdf_loader.h"
#include "hal/linux/realtime_clock.h"

namespace teleloco::simrun {
namespace {

constexpr int kExitBadInput = 1;
constexpr int kExitModelError = 2;

sim::WorldSettings worldSettings(const sim::SceneLayout& layout, const exec::TeleopSettings& t,
                                 bool with_leader) {
  sim::WorldSettings w;
  w.geometry = t.geometry;
  w.base_start = layout.base_start;
  w.arm_mount = layout.arm_mount;
  w.follower_q0 = layout.follower_q0;
  w.with_leader = with_leader;
  w.leader_root = layout.leader_root;
  w.leader_q0 = layout.leader_q0;
  return w;
}

exec::TeleopSettings teleopSettings(const SimOptions& options, const Model& model,
                                    const sim::SceneLayout& layout) {
  exec::TeleopSettings t;
  t.interface = options.interface;
  t.manipulability = options.manipulability;
  try {
    t.stack = loadStackSettings(options.stack_config, model);
  } catch (const ConfigError& e) {
    throw StartupError(e.what(), kExitBadInput);
  }
  // The leader's pivot is its tip at the stand's ergonomic posture, and that posture is the
  // nullspace target (eq. 3).
  Data data;
  forwardKinematics(model, data, layout.leader_q0);
  t.pivot.pose = data.oMtip;
  t.leader_impedance.nullspace_posture = layout.leader_q0;
  t.base_start = layout.base_start;
  return t;
}

sim::DeviceKnowledge deviceKnowledge(const exec::TeleopSettings& t) {
  sim::DeviceKnowledge k;
  k.mouse_axes = t.mouse_axes;
  k.mouse_mapping = t.mouse_mapping;
  k.handle_planner = t.handle_planner;
  k.alignment = t.alignment;
  k.scale = t.scale;
  return k;
}

}  // namespace

double defaultTimeLimit(Experiment experiment) {
  return experiment == Experiment::kPathTracking ? 240.0 : 62.0;
}

SimRun::SimRun(const SimOptions& options) : options_(options) {
  try {
    model_ = std::make_unique<Model>(loadUrdfModel(options.urdf));
  } catch (const ModelError& e) {
    throw StartupError(e.what(), kExitModelError);
  }
  const bool path = options.experiment == Experiment::kPathTracking;
  layout_ = path ? sim::pathTrackingLayout() : sim::targetSelectionLayout();
  const exec::TeleopSettings settings = teleopSettings(options, *model_, layout_);
  const bool arm = options.interface == exec::OperatorInterface::kArm;

  std::error_code error;
  std::filesystem::create_directories(options.out, error);
  if (error) throw StartupError(options.out + ": cannot create the output folder: " + error.message(), kExitBadInput);

  try {
    world_ = std::make_unique<sim::World>(*model_, worldSettings(layout_, settings, arm));
  } catch (const std::invalid_argument& e) {
    throw StartupError(std::string("world: ") + e.what(), kExitBadInput);
  }
  sim::OperatorSettings human;
  human.seed = options.seed;
  const sim::InterfaceKind kind = arm ? sim::InterfaceKind::kArm : sim::InterfaceKind::kMouse;
  if (arm) {
    keys_ = std::make_unique<sim::SimKeyboard>();
  } else {
    mouse_ = std::make_unique<sim::SimMouse>();
  }
  conveyor_ = std::make_unique<sim::Conveyor>(layout_.conveyor);
  const sim::DeviceKnowledge knowledge = deviceKnowledge(settings);
  operator_ = path ? sim::makePathTrackingOperator(kind, human, knowledge, layout_)
                   : sim::makeTargetSelectionOperator(kind, human, knowledge, layout_, *conveyor_);
  const double limit =
      options.time_limit > 0.0 ? options.time_limit : defaultTimeLimit(options.experiment);
  experiment_ = std::make_unique<SimExperiment>(*model_, *world_, options.experiment, layout_,
                                                *conveyor_, *operator_, mouse_.get(), keys_.get(),
                                                limit);
  clock_ = std::make_unique<sim::SimClock>(*experiment_);
  executive_clock_ = clock_.get();
  if (options.realtime) {
    paced_clock_ = std::make_unique<sim::PacedClock>(*clock_, wall_clock_);
    executive_clock_ = paced_clock_.get();
  }
  follower_ = std::make_unique<sim::SimArm>(*world_, sim::ArmSide::kFollower, *clock_);
  if (arm) leader_ = std::make_unique<sim::SimArm>(*world_, sim::ArmSide::kLeader, *clock_);
  base_ = std::make_unique<sim::SimBase>(*world_, *clock_);
  link_ = std::make_unique<sim::LoopbackLink>(options.link_latency);
  ring_ = std::make_unique<exec::TelemetryRing>();
  try {
    writer_ = std::make_unique<exec::CsvLogWriter>(logPath(), *ring_);
    exec::TeleopDevices devices{*follower_, *base_, *link_, mouse_.get(), keys_.get(), leader_.get()};
    system_ = std::make_unique<exec::TeleopSystem>(*model_, settings, devices, *ring_, experiment_.get());
    executive_ = std::make_unique<Executive>(*executive_clock_, *system_, exec::TeleopSystem::frameTable(),
                                             hal::kMillisecond, &hal::monotonicNow);
  } catch (const std::exception& e) {
    throw StartupError(e.what(), kExitBadInput);
  }
  // Lockstep: waiting for the log writer costs no simulated time, so no record is dropped. Paced
  // to the wall clock, the loop must never wait on the writer: a full ring drops (and counts).
  system_->setWaitForTelemetry(!options.realtime);
}

SimRun::~SimRun() {
  if (writer_) writer_->stop();
}

void SimRun::start() {
  try {
    system_->start();
  } catch (const std::exception& e) {
    throw StartupError(e.what(), kExitBadInput);
  }
  writer_->start();
  if (paced_clock_) paced_clock_->anchor();
  wall_start_ = std::chrono::steady_clock::now();
  started_ = true;
}

SimSummary SimRun::runToEnd() {
  if (!started_) start();
  const double limit =
      options_.time_limit > 0.0 ? options_.time_limit : defaultTimeLimit(options_.experiment);
  const auto max_ticks = static_cast<std::uint64_t>(limit * 1000.0) + 1;
  executive_->run(max_ticks);
  const auto wall_end = std::chrono::steady_clock::now();
  system_->stop();
  writer_->stop();
  SimSummary summary;
  summary.sim_seconds = hal::toSeconds(clock_->now());
  summary.wall_seconds = std::chrono::duration<double>(wall_end - wall_start_).count();
  summary.ticks = executive_->ticks();
  summary.records = writer_->written();
  return summary;
}

}  // namespace teleloco::simrun
