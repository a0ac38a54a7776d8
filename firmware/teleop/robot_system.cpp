#include "firmware/teleop/robot_system.h"

#include <limits>
#include <stdexcept>
#include <string>
#include <thread>

#include "control/hqp/tasks.h"
#include "control/model/update.h"
#include "firmware/teleop/device_bring_up.h"
#include "firmware/teleop/teleop_util.h"

namespace teleloco::exec {
namespace {

constexpr hal::Nanoseconds kTick = hal::kMillisecond;
constexpr hal::Nanoseconds kMicro = 1000;

}  // namespace

RobotSystem::RobotSystem(const Model& model, const RobotSettings& settings, const RobotDevices& devices,
                         TelemetryRing& ring, const TruthSource* truth)
    : model_(model),
      settings_(settings),
      devices_(devices),
      ring_(ring),
      truth_(truth),
      supervisor_(settings.link),
      overruns_(settings.overrun_limit),
      reference_(settings.reference_bounds),
      follower_(model, settings.stack, settings.impedance),
      base_limiter_(settings.geometry, settings.base_limits) {
  if (const std::string problem = validate(settings.stack, model); !problem.empty()) {
    throw std::invalid_argument("follower stack: " + problem);
  }
  if (const char* problem = validate(settings.impedance); *problem != '\0') {
    throw std::invalid_argument(std::string("follower impedance: ") + problem);
  }
  if (const char* problem = validate(settings.reference_bounds); *problem != '\0') {
    throw std::invalid_argument(std::string("robot: ") + problem);
  }
  if (const char* problem = validate(settings.link); *problem != '\0') {
    throw std::invalid_argument(std::string("link: ") + problem);
  }
  if (settings.stale_timeout < kMinStaleTimeout) throw std::invalid_argument("stale_timeout must be at least 2 ms");
  if (const char* problem = OverrunWatch::validate(settings.overrun_limit); *problem != '\0') {
    throw std::invalid_argument(problem);
  }
  follower_.setTaskEnabled(TaskKind::kManipulability, settings.manipulability);
  follower_.setTaskEnabled(TaskKind::kDynamicManipulability, settings.manipulability);
}

void RobotSystem::start() {
  // The follower's connection first: it may take seconds (TCP, the arm's own start), and from the
  // base's activation on the drives watch the controller's heartbeat, which only the loop sends —
  // an arm that took longer than their consumer time (100 ms) in between quick-stopped them. Then
  // the base and the link; the follower's torque control last, just before the loop: an arm in
  // torque control expects an answer every period from the moment it starts (20 missed: it stops).
  configureOnly(devices_.follower);
  bringUp(devices_.base);
  bringUp(devices_.link);
  bringUp(devices_.follower);
  if (devices_.follower.read(follower_state_) != hal::Status::kOk || !finite(follower_state_.q)) {
    throw std::runtime_error(std::string(devices_.follower.name()) + ": no valid first state");
  }
  updateModel(model_, follower_data_, toVec(follower_state_.q), toVec(follower_state_.dq),
              follower_.modelParts());
  follower_.reset(follower_data_.q, toVec(follower_state_.tau_measured));
  follower_released_ = false;
  follower_command_ = {};
  reference_.anchor(follower_data_.oMtip);
  odometry_ = settings_.base_start;
  // The watches start with the first tick, not here: the bring-ups before it take time (the
  // base's alone about 0.2 s), which must not count as the follower's or the station's silence.
  watches_started_ = false;
}

void RobotSystem::stop() {
  bringDown(&devices_.follower);
  bringDown(&devices_.base);
  bringDown(&devices_.link);
}

RobotSystem::Table RobotSystem::frameTable(int base_divider) {
  using S = RobotSystem;
  return {{
      {"read", 1, 0, 20 * kMicro, &S::readDevices},
      {"base read", base_divider, 0, 20 * kMicro, &S::readBase},
      {"link in", 1, 0, 20 * kMicro, &S::receiveCommand},
      {"follower", 1, 0, 100 * kMicro, &S::followerControl},
      {"base", 1, 0, 10 * kMicro, &S::baseControl},
      {"write", 1, 0, 20 * kMicro, &S::writeDevices},
      {"base write", base_divider, 0, 20 * kMicro, &S::writeBase},
      {"link out", 1, 0, 20 * kMicro, &S::sendStatus},
      {"telemetry", 10, 9, 20 * kMicro, &S::recordTelemetry},
  }};
}

void RobotSystem::readDevices(hal::Nanoseconds now) {
  faults_now_ = 0;
  // One Δt for everything this tick, from the clock and clamped: a late tick must not make the
  // integrators jump. The overrun policy tolerates overrun_limit late ticks in a row.
  const hal::Nanoseconds elapsed = last_tick_ < 0 ? kTick : now - last_tick_;
  last_tick_ = now;
  dt_ = std::clamp(hal::toSeconds(elapsed), kMinStep, kMaxStep);

  if (!watches_started_) {
    follower_sequence_.start(follower_state_.sequence, now);
    supervisor_.start(now);
    watches_started_ = true;
  }
  const std::uint64_t previous_sequence = follower_state_.sequence;
  const bool ok = devices_.follower.read(follower_state_) == hal::Status::kOk && follower_state_.faults == 0 &&
                  follower_sequence_.update(follower_state_.sequence, now, settings_.stale_timeout) &&
                  now - follower_state_.stamp <= settings_.stale_timeout && finite(follower_state_.q) &&
                  finite(follower_state_.dq);
  fault(ok, kFaultFollowerState);
  fault(!follower_released_, kFaultFollowerReleased);
  fault(!needs_person_, kFaultNeedsPerson);
  // The overrun policy: a tick is late when it starts past 1.5 periods while the arm kept its pace
  // (its state ids, its own milliseconds, advanced by more than one: we missed its cycles). When
  // the arm itself was slow — ids advancing by one, as in an emulated HIL world that falls behind
  // — the loop paced by it is not late; the state watches above judge the arm.
  const bool arm_kept_pace = ok && follower_state_.sequence > previous_sequence + 1;
  fault(overruns_.update(elapsed, arm_kept_pace), kFaultOverrun);
  if (ok) {
    updateModel(model_, follower_data_, toVec(follower_state_.q), toVec(follower_state_.dq),
                follower_.modelParts());
  }
  fault(base_ok_, kFaultBaseState);
}

void RobotSystem::readBase(hal::Nanoseconds now) {
  base_ok_ = devices_.base.read(base_state_) == hal::Status::kOk && base_state_.faults == 0 &&
             now - base_state_.stamp <= settings_.stale_timeout;
  fault(base_ok_, kFaultBaseState);
}

void RobotSystem::receiveCommand(hal::Nanoseconds now) {
  hal::LinkCommand incoming;
  const bool fresh = devices_.link.receive(incoming) == hal::Status::kOk;
  if (fresh) {
    command_ = incoming;
    have_command_ = true;
  }
  // The link's own loss is the supervisor's input, not a reason to stay unhealthy.
  const bool healthy = ((faults_now_ | faults_) & ~kFaultLink) == 0;
  const bool engage = fresh && (command_.flags & hal::kLinkFlagEngage) != 0;
  // The operator's engage on a robot whose faults a recovery may clear asks for one (between ticks).
  const std::uint32_t faults = faults_now_ | faults_;
  if (engage && (faults & kRecoverableFaults) != 0 && !needs_person_) recovery_wanted_ = true;
  hal::LinkState state = supervisor_.update(now, fresh, healthy, engage);
  // Before the first command the robot waits for its station (holding): a state, not a fault.
  fault(!have_command_ || supervisor_.age(now) <= settings_.link.lost, kFaultLink);

  // The station's own view of the link: live, or engaging (it sends the flag only while its view
  // is fresh, so the flag never overrides a station that shows the link lost).
  const bool station_live =
      command_.station_state == hal::LinkState::kLive ||
      (command_.station_state == hal::LinkState::kAwaitingEngage && (command_.flags & hal::kLinkFlagEngage) != 0);
  // Both views must be live: when the station's lapses, so does the robot's, and only a re-engage
  // (a new epoch, anchored anew) moves again; the station is told (robot_state) and offers it.
  if (have_command_ && !station_live) {
    supervisor_.requireEngage();
    state = supervisor_.state();
  }
  const bool was_moving = moving_;
  // An epoch whose motion was interrupted is spent: the operator's offset went on meanwhile, so
  // resuming it would step the reference by that much. Motion resumes only with a new epoch
  // (a re-engage), which anchors at the tip's measured pose: no jump.
  const bool new_epoch = command_.epoch != anchored_epoch_;
  moving_ = have_command_ && state == hal::LinkState::kLive && station_live && (new_epoch || !epoch_spent_);
  if (was_moving && !moving_) epoch_spent_ = true;
  if (moving_ && (new_epoch || !was_moving)) {
    reference_.anchor(follower_data_.oMtip);
    anchored_epoch_ = command_.epoch;
    epoch_spent_ = false;
  }
  if (moving_ && command_.control_mode == 1) {
    const OffsetFrame frame =
        command_.interface == hal::LinkInterface::kMouse ? OffsetFrame::kAnchorTip : OffsetFrame::kRoot;
    reference_.update(frame, unpackPose(command_.offset_position, command_.offset_quaternion),
                      fromArray(command_.twist), follower_data_.oMtip);
  } else {
    reference_.hold();
  }
}

RecoveryReport RobotSystem::recover(hal::Nanoseconds now) {
  recovery_wanted_ = false;
  RecoveryReport report;
  const auto refused = [&](hal::Device& device, int& refusals) {
    report.refused = device.error();
    report.needs_person = ++refusals >= kRecoveryAttempts;
    needs_person_ = needs_person_ || report.needs_person;
  };
  if ((faults_ & kFaultBaseState) != 0) {
    if (devices_.base.recover() == hal::Status::kOk) {
      base_refusals_ = 0;
      base_ok_ = true;
      faults_ &= ~kFaultBaseState;  // until the next tick judges it again: no second recovery
      report.base = true;
    } else {
      refused(devices_.base, base_refusals_);
    }
  }
  const bool follower_faulted = follower_released_ || (faults_ & kFaultFollowerState) != 0;
  if (follower_faulted && !needs_person_) {
    hal::ArmState state;
    if (devices_.follower.recover() == hal::Status::kOk && devices_.follower.read(state) == hal::Status::kOk &&
        state.faults == 0 && finite(state.q) && finite(state.dq)) {
      // Re-taken where it is: the model, the impedance's reference and the torque's rate limit
      // start from the measured state, the reference from the measured tip.
      follower_state_ = state;
      updateModel(model_, follower_data_, toVec(state.q), toVec(state.dq), follower_.modelParts());
      follower_.reset(follower_data_.q, toVec(state.tau_measured));
      follower_command_ = {};
      follower_released_ = false;
      follower_sequence_.start(state.sequence, now);
      reference_.anchor(follower_data_.oMtip);
      follower_refusals_ = 0;
      faults_ &= ~(kFaultFollowerState | kFaultFollowerReleased);
      report.follower = true;
    } else {
      refused(devices_.follower, follower_refusals_);
    }
  }
  // Whatever came back, the motion before is over: only a new epoch moves (the supervisor is in
  // its safe state until the faults are gone, then waits for the engage).
  epoch_spent_ = true;
  moving_ = false;
  return report;
}

void RobotSystem::followerControl(hal::Nanoseconds) {
  // Holding the arm under impedance needs its state: on one that cannot be trusted the torques
  // would be computed for where the arm was and applied wherever it is now (a world that stalled
  // and went on swung the arm into its limits that way). So the arm is released to its own
  // holding, on its own live state; the last good torque goes with the release, once.
  follower_released_ = follower_released_ || (faults_now_ & kFaultFollowerState) != 0;
  if (follower_released_) {
    follower_command_.release = true;
    follower_command_.sequence = follower_state_.sequence;
    return;
  }
  const bool hold = !moving_ || faults_now_ != 0;
  const VecN& tau = follower_.update(follower_data_, reference_.reference(), hold, dt_);
  fault(follower_.fault() != FollowerFault::kSolver, kFaultSolver);
  fault(follower_.fault() != FollowerFault::kTorque, kFaultTorque);
  copyTo(follower_command_.tau, tau);
  follower_command_.sequence = follower_state_.sequence;
}

void RobotSystem::baseControl(hal::Nanoseconds) {
  const bool drive = moving_ && faults_now_ == 0 && command_.control_mode == 0;
  const Vec3 desired = drive ? Vec3(fromArray(command_.base_twist)) : Vec3::Zero();
  const Vec3& twist = base_limiter_.update(desired, dt_);
  copyTo(base_command_.wheel_velocity, wheelSpeedsFromTwist(settings_.geometry, twist));

  // Odometry from the measured wheels, integrated in the world frame.
  measured_twist_ = twistFromWheelSpeeds(settings_.geometry, fromArray(base_state_.wheel_velocity));
  const double c = std::cos(odometry_.z()), s = std::sin(odometry_.z());
  odometry_ += dt_ * Vec3(c * measured_twist_.x() - s * measured_twist_.y(),
                          s * measured_twist_.x() + c * measured_twist_.y(), measured_twist_.z());
}

void RobotSystem::writeDevices(hal::Nanoseconds) {
  fault(devices_.follower.write(follower_command_) == hal::Status::kOk, kFaultWrite);
}

void RobotSystem::writeBase(hal::Nanoseconds) {
  fault(devices_.base.write(base_command_) == hal::Status::kOk, kFaultWrite);
}

void RobotSystem::sendStatus(hal::Nanoseconds) {
  faults_ = faults_now_;
  faults_seen_ |= faults_now_;
  hal::LinkStatus s;
  packPose(follower_data_.oMtip, s.tip_position, s.tip_quaternion);
  s.control_mode = command_.control_mode;
  s.motion_mode = command_.motion_mode;
  s.epoch = anchored_epoch_;
  s.faults = faults_;
  s.hqp_status = static_cast<std::uint8_t>(follower_.solverResult().status);
  s.robot_state = supervisor_.state();
  copyTo(s.base_twist, measured_twist_);
  (void)devices_.link.send(s);  // a refused status is the station's loss to judge, on its clock
}

void RobotSystem::recordTelemetry(hal::Nanoseconds now) {
  TelemetryRecord r;
  r.time = now;
  r.control_mode = command_.control_mode;
  r.motion_mode = command_.motion_mode;
  const hqp::Result& result = follower_.solverResult();
  r.hqp_status = static_cast<std::uint8_t>(result.status);
  r.holding = moving_ && faults_ == 0 ? 0 : 1;
  r.link_state = static_cast<std::uint8_t>(supervisor_.state());
  r.faults = faults_;
  r.epoch = anchored_epoch_;
  r.reference_bounded = reference_.bounded() ? 1 : 0;
  r.joints_bounded = static_cast<std::uint8_t>(follower_.referenceBounded());
  r.hqp_iterations = result.iterations;
  copyTo(r.base_twist, base_limiter_.twist());
  r.wheels = base_command_.wheel_velocity;
  r.q = follower_state_.q;
  copyTo(r.qd_star, follower_.velocityCommand());
  r.tau = follower_command_.tau;
  const Pose& tip = follower_data_.oMtip;
  packPose(tip, r.tip, r.tip_quaternion);
  const TipReference& reference = reference_.reference();
  copyTo(r.reference, reference.pose.p);
  copyTo(r.base_pose, odometry_);
  r.manipulability = follower_data_.m;
  r.error_position = (reference.pose.p - tip.p).norm();
  r.error_rotation = orientationError(reference.pose.R, tip.R).norm();
  for (std::size_t k = 0; k < r.objectives.size(); ++k) r.objectives[k] = result.objectives[k];
  r.arm_success_rate = double(follower_state_.command_success_rate);
  r.arm_states_lost = follower_state_.states_lost;
  r.base_drive_error = base_state_.drive_error;
  const hal::LinkQuality quality = devices_.link.quality();
  r.link_round_trip = quality.round_trip;
  r.link_success_rate = double(quality.success_rate);
  r.link_age = hal::toSeconds(supervisor_.age(now));
  r.follower_state_age = hal::toSeconds(now - follower_state_.stamp);
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  r.truth_tip.fill(kNaN);
  r.truth_base.fill(kNaN);
  if (truth_) truth_->fill(r);
  if (!ring_.push(r)) ++dropped_;
}

void RobotSystem::idle() {
  // Leave room for the next record; the writer thread drains it meanwhile.
  while (wait_for_telemetry_ && ring_.size() + 1 >= ring_.capacity()) std::this_thread::yield();
}

}  // namespace teleloco::exec
