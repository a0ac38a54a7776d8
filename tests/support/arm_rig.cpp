#include "tests/support/arm_rig.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "control/model/dynamics.h"
#include "tests/support/panda.h"
#include "control/model/kinematics.h"

namespace teleloco::test {
namespace {

sim::WorldSettings followerOnly() {
  sim::WorldSettings s;
  s.with_leader = false;
  s.arm_mount.p = Vec3(0.15, 0.0, 0.40);
  s.follower_q0 << 0.0, 0.2, 0.0, -2.2, 0.0, 2.4, 0.785;
  return s;
}

}  // namespace

ArmRig::ArmRig(const Model& model, const ArmRigOptions& options)
    : world_(model, followerOnly()),
      plant_(world_, model, sim::ArmSide::kFollower),
      client_timeout_(options.client_timeout) {
  sim::ArmServerSettings server = options.server;
  server.port = 0;
  server.udp_port = 0;
  server_ = std::make_unique<sim::ArmServer>(server, plant_);
  if (options.relay) {
    sim::RelaySettings relay = options.relay_settings;
    relay.port_a = relay.port_b = relay.target_a = 0;
    relay.target_b = server_->udpPort();
    relay_ = std::make_unique<sim::UdpImpairmentRelay>(relay);
    relay_->start();
  }
  thread_ = std::thread([this] { serve(); });
}

ArmRig::~ArmRig() {
  stopServer();  // (closeServer() may have gone before)
  if (relay_) relay_->stop();
}

hal::UdpArmSettings ArmRig::clientSettings() const {
  hal::UdpArmSettings s;
  s.name = "test arm";
  s.address = "127.0.0.1";
  s.local_address = "127.0.0.1";
  s.port = server_->tcpPort();
  s.connect_timeout = s.request_timeout = client_timeout_;
  if (relay_) {
    s.announce_udp_port = relay_->portB();
    s.arm_udp_port = relay_->portA();
  }
  return s;
}

void ArmRig::connectRelay(const hal::UdpArm& arm) {
  if (relay_) relay_->setTarget(sim::Direction::kBToA, arm.localUdpPort());
}

void ArmRig::stopServer() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void ArmRig::closeServer() {
  stopServer();
  server_.reset();
}

void ArmRig::serve() {
  hal::RealTimeClock clock;
  hal::Nanoseconds next = clock.now();
  hal::Nanoseconds last_cycle = 0;
  const int steps = static_cast<int>(std::lround(1e-3 / world_.step_size()));
  while (!stop_.load(std::memory_order_relaxed)) {
    // A late wake-up (a stall of the host) is not made up by cycles in a burst, which would give
    // the controller no time to answer: the next cycle comes a full period after this one.
    next = std::max(next + hal::kMillisecond, clock.now() + hal::kMillisecond / 2);
    clock.sleepUntil(next);
    const hal::Nanoseconds woke = clock.now();
    if (last_cycle > 0 && woke - last_cycle > 15 * hal::kMillisecond) ++view_.stalls;
    last_cycle = woke;
    server_->applyCommands();
    for (int i = 0; i < steps; ++i) world_.step();
    server_->sendState(clock.now());
    const auto mode = server_->mode();
    view_.mode = static_cast<std::uint8_t>(mode);
    if (mode == armwire::ArmMode::kReflex && view_.reflex_time.load() == 0) view_.reflex_time = clock.now();
    if (mode == armwire::ArmMode::kTorque) {
      const std::uint64_t cycles = view_.torque_cycles.load() + 1;
      if (cycles >= 100) view_.success_rate = double(server_->successRate());
      view_.torque_cycles = cycles;
    }
  }
}

hal::Status HoldingClient::tick(hal::ArmState& state) {
  const hal::Status status = arm_.read(state);
  const Eigen::Map<const VecN> q(state.q.data());
  const Eigen::Map<const VecN> dq(state.dq.data());
  if (!have_hold_) {
    q_hold_ = q;
    have_hold_ = true;
  }
  forwardKinematics(model_, data_, q);
  computeGravity(model_, data_);
  const VecN tau = data_.g + 50.0 * (q_hold_ - q) - 5.0 * dq;
  hal::ArmCommand command;
  for (int i = 0; i < kDof; ++i) command.tau[std::size_t(i)] = tau(i);
  command.sequence = state.sequence;
  (void)arm_.write(command);
  return status;
}

ClientRun HoldingClient::run(int ticks, const OnTick& on_tick) {
  hal::ArmState state;
  ClientRun run;
  std::uint64_t previous = 0;
  hal::Nanoseconds last_tick = hal::monotonicNow();
  for (int i = 0; i < ticks; ++i) {
    (void)arm_.waitForState(hal::kMillisecond);
    const hal::Nanoseconds now = hal::monotonicNow();
    run.stalls += now - last_tick > 15 * hal::kMillisecond;
    last_tick = now;
    const hal::Status status = tick(state);
    ++run.ticks;
    run.error_ticks += status != hal::Status::kOk;
    run.fault_ticks += state.faults != 0;
    run.backwards += state.sequence < previous;
    previous = state.sequence;
    if (on_tick && !on_tick(state)) break;
  }
  return run;
}

ActiveArm::ActiveArm(const ArmRigOptions& options)
    : rig(pandaModel(), options), arm(rig.clientSettings(), clock), client(pandaModel(), arm) {
  if (arm.configure() != hal::Status::kOk) throw std::runtime_error(arm.error());
  rig.connectRelay(arm);
  if (arm.activate() != hal::Status::kOk) throw std::runtime_error(arm.error());
}

}  // namespace teleloco::test
