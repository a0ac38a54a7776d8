#include "firmware/teleop/teleop_system.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>

#include "control/hqp/tasks.h"
#include "control/model/dynamics.h"
#include "control/model/update.h"

namespace teleloco::exec {
namespace {

constexpr hal::Nanoseconds kTick = hal::kMillisecond;
constexpr hal::Nanoseconds kMicro = 1000;

VecN toVec(const hal::JointArray& a) { return Eigen::Map<const VecN>(a.data()); }

bool finite(const hal::JointArray& a) {
  return std::all_of(a.begin(), a.end(), [](double x) { return std::isfinite(x); });
}

template <std::size_t N, class Vector>
void copyTo(std::array<double, N>& out, const Vector& v) {
  for (std::size_t i = 0; i < N; ++i) out[i] = v(Eigen::Index(i));
}

Mat3 rotationFromQuaternion(const std::array<double, 4>& wxyz) {
  Eigen::Quaterniond quaternion(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  return quaternion.normalized().toRotationMatrix();
}

void setPose(hal::LinkMessage& message, const Pose& pose) {
  const Eigen::Quaterniond quaternion(pose.R);
  copyTo(message.position, pose.p);
  message.quaternion = {quaternion.w(), quaternion.x(), quaternion.y(), quaternion.z()};
}

ModeRequest keyRequest(std::array<DebouncedButton, 3>& keys, const hal::KeyState& state, double t) {
  ModeRequest request;
  request.select_locomotion = keys[0].update(state.isHeld(hal::kKeyLocomotion), t);
  request.select_manipulation = keys[1].update(state.isHeld(hal::kKeyManipulation), t);
  request.toggle_motion = keys[2].update(state.isHeld(hal::kKeyMotionMode), t);
  return request;
}

}  // namespace

TeleopSystem::TeleopSystem(const Model& model, const TeleopSettings& settings,
                           const TeleopDevices& devices, TelemetryRing& ring,
                           const TruthSource* truth)
    : model_(model),
      settings_(settings),
      devices_(devices),
      ring_(ring),
      truth_(truth),
      mouse_(settings.mouse_axes, settings.mouse_mapping, Pose{}),
      arm_(settings.leader_impedance, settings.handle_planner, settings.pivot, settings.alignment,
           settings.scale),
      follower_(model, settings.stack, settings.impedance),
      base_limiter_(settings.geometry, settings.base_limits) {
  if (const std::string problem = validate(settings.stack, model); !problem.empty()) {
    throw std::invalid_argument("follower stack: " + problem);
  }
  if (const char* problem = validate(settings.mouse_axes); *problem != '\0') {
    throw std::invalid_argument(std::string("mouse axes: ") + problem);
  }
  if (const char* problem = validate(settings.mouse_mapping); *problem != '\0') {
    throw std::invalid_argument(std::string("mouse mapping: ") + problem);
  }
  if (settings.interface == OperatorInterface::kMouse && !devices.mouse) {
    throw std::invalid_argument("the 3D mouse interface needs a mouse device");
  }
  if (settings.interface == OperatorInterface::kArm && (!devices.keys || !devices.leader)) {
    throw std::invalid_argument("the arm interface needs a leader arm and a keyboard");
  }
  if (!(settings.scale > 0.0) || !std::isfinite(settings.scale)) {
    throw std::invalid_argument("the arm interface's motion scale must be positive");
  }
  if (settings.stale_timeout < 2 * kTick) {
    throw std::invalid_argument("stale_timeout must be at least 2 ms");
  }
  follower_.setTaskEnabled(TaskKind::kManipulability, settings.manipulability);
  follower_.setTaskEnabled(TaskKind::kDynamicManipulability, settings.manipulability);
}

void TeleopSystem::start() {
  auto bringUp = [](hal::Device& device) {
    const bool configured = device.state() == hal::DeviceState::kInactive ||
                            device.configure() == hal::Status::kOk;
    if (!configured || device.activate() != hal::Status::kOk) {
      const std::string why = device.error();
      throw std::runtime_error(why.empty() ? std::string(device.name()) + ": could not be configured and activated" : why);
    }
  };
  bringUp(devices_.follower);
  bringUp(devices_.base);
  bringUp(devices_.link);
  if (devices_.mouse) bringUp(*devices_.mouse);
  if (devices_.keys) bringUp(*devices_.keys);
  if (devices_.leader) bringUp(*devices_.leader);

  if (devices_.follower.read(follower_state_) != hal::Status::kOk || !finite(follower_state_.q)) {
    throw std::runtime_error(std::string(devices_.follower.name()) + ": no valid first state");
  }
  last_follower_sequence_ = follower_state_.sequence;
  updateModel(model_, follower_data_, toVec(follower_state_.q), toVec(follower_state_.dq));
  follower_.reset(follower_data_.q, toVec(follower_state_.tau_measured));
  const Pose& tip = follower_data_.oMtip;
  mouse_ = MouseTeleoperation(settings_.mouse_axes, settings_.mouse_mapping, tip);
  tip_reference_.pose = tip;
  setPose(command_, tip);
  command_time_ = follower_state_.stamp;
  have_command_ = true;
  odometry_ = settings_.base_start;
  if (devices_.leader) {
    if (devices_.leader->read(leader_state_) != hal::Status::kOk || !finite(leader_state_.q)) {
      throw std::runtime_error(std::string(devices_.leader->name()) + ": no valid first state");
    }
    updateModel(model_, leader_data_, toVec(leader_state_.q), toVec(leader_state_.dq));
    arm_.anchor(tip, leader_data_.oMtip);
  }
}

void TeleopSystem::stop() {
  auto bringDown = [](hal::Device* device) {
    if (device && device->state() == hal::DeviceState::kActive &&
        device->deactivate() != hal::Status::kOk) {
      device->onError();
    }
  };
  bringDown(&devices_.follower);
  bringDown(&devices_.base);
  bringDown(&devices_.link);
  bringDown(devices_.mouse);
  bringDown(devices_.keys);
  bringDown(devices_.leader);
}

TeleopSystem::Table TeleopSystem::frameTable(int base_divider) {
  using S = TeleopSystem;
  return {{
      {"read", 1, 0, 20 * kMicro, &S::readDevices},
      {"base read", base_divider, 0, 20 * kMicro, &S::readBase},
      {"mouse", 20, 0, 20 * kMicro, &S::mouseInterface},
      {"leader", 1, 0, 50 * kMicro, &S::armInterface},
      {"link", 1, 0, 10 * kMicro, &S::sendCommand},
      {"follower", 1, 0, 100 * kMicro, &S::followerControl},
      {"base", 1, 0, 10 * kMicro, &S::baseControl},
      {"write", 1, 0, 20 * kMicro, &S::writeDevices},
      {"base write", base_divider, 0, 20 * kMicro, &S::writeBase},
      {"telemetry", 10, 9, 20 * kMicro, &S::recordTelemetry},
  }};
}

void TeleopSystem::supervise(bool ok, std::uint32_t fault) {
  if (!ok) faults_ |= fault;
}

double TeleopSystem::tickSeconds(hal::Nanoseconds now) {
  // dt from the clock, clamped: a late tick must not make the integrators jump.
  const hal::Nanoseconds elapsed = last_tick_ < 0 ? kTick : now - last_tick_;
  last_tick_ = now;
  return std::clamp(hal::toSeconds(elapsed), 0.5e-3, 5e-3);
}

ControlMode TeleopSystem::controlMode() const {
  return settings_.interface == OperatorInterface::kMouse ? mouse_.modes().control()
                                                          : arm_.modes().control();
}

void TeleopSystem::readDevices(hal::Nanoseconds now) {
  dt_ = tickSeconds(now);
  const bool follower_ok = devices_.follower.read(follower_state_) == hal::Status::kOk &&
                           follower_state_.sequence > last_follower_sequence_ &&
                           now - follower_state_.stamp <= settings_.stale_timeout &&
                           finite(follower_state_.q) && finite(follower_state_.dq);
  last_follower_sequence_ = follower_state_.sequence;
  supervise(follower_ok, kFaultFollowerState);
  if (devices_.leader) {
    const bool leader_ok = devices_.leader->read(leader_state_) == hal::Status::kOk &&
                           now - leader_state_.stamp <= settings_.stale_timeout &&
                           finite(leader_state_.q) && finite(leader_state_.dq);
    supervise(leader_ok, kFaultOperatorInput);
  }
  if (devices_.keys) supervise(devices_.keys->read(key_state_) == hal::Status::kOk, kFaultOperatorInput);
}

void TeleopSystem::readBase(hal::Nanoseconds now) {
  const bool base_ok = devices_.base.read(base_state_) == hal::Status::kOk &&
                       now - base_state_.stamp <= settings_.stale_timeout;
  supervise(base_ok, kFaultBaseState);
}

void TeleopSystem::mouseInterface(hal::Nanoseconds now) {
  if (settings_.interface != OperatorInterface::kMouse) return;
  const bool ok = devices_.mouse->read(mouse_state_) == hal::Status::kOk;
  supervise(ok, kFaultOperatorInput);
  const double t = hal::toSeconds(now);
  ModeRequest request;
  request.toggle_control = mouse_buttons_[0].update(ok && mouse_state_.buttons[0], t);
  request.toggle_motion = mouse_buttons_[1].update(ok && mouse_state_.buttons[1], t);
  const Vec6 axes = ok && faults_ == 0 ? Vec6(Eigen::Map<const Vec6>(mouse_state_.axes.data()))
                                       : Vec6::Zero();
  mouse_.sample(axes, request, follower_data_.oMtip);
}

void TeleopSystem::armInterface(hal::Nanoseconds now) {
  if (settings_.interface != OperatorInterface::kArm) return;
  updateModel(model_, leader_data_, toVec(leader_state_.q), toVec(leader_state_.dq));
  computeCoriolisMatrix(model_, leader_data_);
  computeOperationalCoriolis(leader_data_);
  const ModeRequest request = keyRequest(keys_, key_state_, hal::toSeconds(now));
  arm_.update(leader_data_, request, follower_data_.oMtip, dt_);
  // The safe state of the leader is pure gravity compensation.
  const VecN tau = faults_ == 0 ? arm_.leaderTorque() : leader_data_.g;
  copyTo(leader_command_.tau, tau);
  leader_command_.sequence = leader_state_.sequence;
}

void TeleopSystem::sendCommand(hal::Nanoseconds now) {
  const bool mouse = settings_.interface == OperatorInterface::kMouse;
  const ModeManager& modes = mouse ? mouse_.modes() : arm_.modes();
  hal::LinkMessage message;
  message.control_mode = modes.control() == ControlMode::kManipulation ? 1 : 0;
  message.motion_mode = modes.motion() == MotionMode::kRotation ? 1 : 0;
  message.sequence = ++link_sequence_;
  message.stamp = now;
  setPose(message, mouse ? mouse_.reference() : arm_.reference());
  copyTo(message.base_twist, mouse ? mouse_.baseTwist() : arm_.baseTwist());
  supervise(devices_.link.send(message) == hal::Status::kOk, kFaultLink);
}

void TeleopSystem::followerControl(hal::Nanoseconds now) {
  hal::LinkMessage message;
  if (devices_.link.receive(message) == hal::Status::kOk && message.version == hal::kLinkVersion &&
      message.sequence != command_.sequence) {
    command_ = message;
    command_time_ = now;
  }
  supervise(now - command_time_ <= settings_.stale_timeout, kFaultLink);

  updateModel(model_, follower_data_, toVec(follower_state_.q), toVec(follower_state_.dq));
  tip_reference_.pose.R = rotationFromQuaternion(command_.quaternion);
  tip_reference_.pose.p = Eigen::Map<const Vec3>(command_.position.data());
  const VecN& tau = follower_.update(follower_data_, tip_reference_, faults_ != 0, dt_);
  supervise(follower_.fault() != FollowerFault::kSolver, kFaultSolver);
  supervise(follower_.fault() != FollowerFault::kTorque, kFaultTorque);
  copyTo(follower_command_.tau, tau);
  follower_command_.sequence = follower_state_.sequence;
}

void TeleopSystem::baseControl(hal::Nanoseconds) {
  const bool drive = faults_ == 0 && command_.control_mode == 0;
  const Vec3 desired = drive ? Vec3(Eigen::Map<const Vec3>(command_.base_twist.data())) : Vec3::Zero();
  const Vec3& twist = base_limiter_.update(desired, dt_);
  copyTo(base_command_.wheel_velocity, wheelSpeedsFromTwist(settings_.geometry, twist));

  // Odometry from the measured wheels, integrated in the world frame.
  const Vec3 measured = twistFromWheelSpeeds(
      settings_.geometry, Eigen::Map<const WheelSpeeds>(base_state_.wheel_velocity.data()));
  const double c = std::cos(odometry_.z()), s = std::sin(odometry_.z());
  odometry_ += dt_ * Vec3(c * measured.x() - s * measured.y(), s * measured.x() + c * measured.y(),
                          measured.z());
}

void TeleopSystem::writeDevices(hal::Nanoseconds) {
  supervise(devices_.follower.write(follower_command_) == hal::Status::kOk, kFaultWrite);
  if (settings_.interface == OperatorInterface::kArm) {
    supervise(devices_.leader->write(leader_command_) == hal::Status::kOk, kFaultWrite);
  }
}

void TeleopSystem::writeBase(hal::Nanoseconds) {
  supervise(devices_.base.write(base_command_) == hal::Status::kOk, kFaultWrite);
}

void TeleopSystem::recordTelemetry(hal::Nanoseconds now) {
  TelemetryRecord r;
  const ModeManager& modes =
      settings_.interface == OperatorInterface::kMouse ? mouse_.modes() : arm_.modes();
  r.time = now;
  r.control_mode = modes.control() == ControlMode::kManipulation ? 1 : 0;
  r.motion_mode = modes.motion() == MotionMode::kRotation ? 1 : 0;
  const hqp::Result& result = follower_.solverResult();
  r.hqp_status = static_cast<std::uint8_t>(result.status);
  r.holding = faults_ != 0 ? 1 : 0;
  r.faults = faults_;
  r.hqp_iterations = result.iterations;
  copyTo(r.base_twist, base_limiter_.twist());
  r.wheels = base_command_.wheel_velocity;
  r.q = follower_state_.q;
  copyTo(r.qd_star, follower_.velocityCommand());
  r.tau = follower_command_.tau;
  const Pose& tip = follower_data_.oMtip;
  copyTo(r.tip, tip.p);
  const Eigen::Quaterniond quaternion(tip.R);
  r.tip_quaternion = {quaternion.w(), quaternion.x(), quaternion.y(), quaternion.z()};
  copyTo(r.reference, tip_reference_.pose.p);
  copyTo(r.base_pose, odometry_);
  r.manipulability = follower_data_.m;
  r.error_position = (tip_reference_.pose.p - tip.p).norm();
  r.error_rotation = orientationError(tip_reference_.pose.R, tip.R).norm();
  for (std::size_t k = 0; k < r.objectives.size(); ++k) r.objectives[k] = result.objectives[k];
  r.arm_success_rate = double(follower_state_.command_success_rate);
  r.arm_states_lost = follower_state_.states_lost;
  r.base_drive_error = base_state_.drive_error;
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  r.truth_tip.fill(kNaN);
  r.truth_base.fill(kNaN);
  if (truth_) truth_->fill(r);
  if (!ring_.push(r)) ++dropped_;
}

void TeleopSystem::idle() {
  // Leave room for the next record; the writer thread drains it meanwhile.
  while (wait_for_telemetry_ && ring_.size() + 1 >= ring_.capacity()) std::this_thread::yield();
}

}  // namespace teleloco::exec
