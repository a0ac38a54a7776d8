#include "firmware/teleop/station_system.h"

#include <limits>
#include <stdexcept>
#include <string>

#include "control/model/dynamics.h"
#include "control/model/operational_space.h"
#include "control/model/update.h"
#include "firmware/teleop/device_bring_up.h"
#include "firmware/teleop/robot_faults.h"
#include "firmware/teleop/teleop_util.h"

namespace teleloco::exec {
namespace {

constexpr hal::Nanoseconds kTick = hal::kMillisecond;
constexpr hal::Nanoseconds kMicro = 1000;
constexpr int kMouseDivider = 20;  ///< the 3D mouse's 50 Hz

/// A stamp from the future, or older than the last one, is a broken device clock; 0 says the
/// device has had no event yet.
bool plausibleStamp(hal::Nanoseconds stamp, hal::Nanoseconds last, hal::Nanoseconds now) {
  return stamp == 0 || (stamp <= now && stamp >= last);
}

}  // namespace

StationSystem::StationSystem(const Model& model, const StationSettings& settings, const StationDevices& devices)
    : model_(model),
      settings_(settings),
      devices_(devices),
      mouse_(settings.mouse_axes, settings.mouse_mapping, hal::toSeconds(kMouseDivider * kTick), settings.initial_mode),
      arm_(settings.leader_impedance, settings.handle_planner, settings.pivot, settings.alignment, settings.scale,
           settings.initial_mode),
      leader_safety_(model.tau_max, settings.leader_torque_rate_max),
      supervisor_(settings.link),
      overruns_(settings.overrun_limit) {
  if (const char* problem = validate(settings.mouse_axes); *problem != '\0') {
    throw std::invalid_argument(std::string("mouse axes: ") + problem);
  }
  if (const char* problem = validate(settings.mouse_mapping); *problem != '\0') {
    throw std::invalid_argument(std::string("mouse mapping: ") + problem);
  }
  if (const char* problem = validate(settings.link); *problem != '\0') {
    throw std::invalid_argument(std::string("link: ") + problem);
  }
  if (settings.interface == OperatorInterface::kMouse && !devices.mouse) {
    throw std::invalid_argument("the 3D mouse interface needs a mouse device");
  }
  if (settings.interface == OperatorInterface::kArm && !devices.leader) {
    throw std::invalid_argument("the arm interface needs a leader arm");
  }
  if (!(settings.scale > 0.0) || !std::isfinite(settings.scale)) {
    throw std::invalid_argument("the arm interface's motion scale must be positive");
  }
  if (!(settings.leader_torque_rate_max > 0.0)) {
    throw std::invalid_argument("leader torque rate limit must be > 0 N·m/s");
  }
  if (settings.stale_timeout < kMinStaleTimeout) throw std::invalid_argument("stale_timeout must be at least 2 ms");
  if (const char* problem = OverrunWatch::validate(settings.overrun_limit); *problem != '\0') {
    throw std::invalid_argument(problem);
  }
}

void StationSystem::start() {
  // The leader arm last, just before the loop (it expects an answer every period once started).
  bringUp(devices_.link);
  if (devices_.keys) bringUp(*devices_.keys);
  if (devices_.mouse) bringUp(*devices_.mouse);
  if (devices_.leader) {
    bringUp(*devices_.leader);
    if (devices_.leader->read(leader_state_) != hal::Status::kOk || !finite(leader_state_.q)) {
      throw std::runtime_error(std::string(devices_.leader->name()) + ": no valid first state");
    }
    updateModel(model_, leader_data_, toVec(leader_state_.q), toVec(leader_state_.dq));
    arm_.anchor(leader_data_.oMtip);
    leader_safety_.reset(toVec(leader_state_.tau_measured));
  }
  // Any first stamp is plausible (an input may have been idle since before the station started).
  last_mouse_stamp_ = last_key_stamp_ = std::numeric_limits<hal::Nanoseconds>::min();
  // The watches start with the first tick (the bring-ups before it take time).
  watches_started_ = false;
}

bool StationSystem::recover(hal::Nanoseconds now, const char*& why) {
  recovery_wanted_ = false;
  why = "";
  if (!devices_.leader) return true;
  hal::ArmState state;
  if (devices_.leader->recover() != hal::Status::kOk || devices_.leader->read(state) != hal::Status::kOk ||
      state.faults != 0 || !finite(state.q) || !finite(state.dq)) {
    why = devices_.leader->error();
    return false;
  }
  // Re-taken where the operator holds it: the model, the rate limit from the measured torque.
  leader_state_ = state;
  updateModel(model_, leader_data_, toVec(state.q), toVec(state.dq));
  leader_safety_.reset(toVec(state.tau_measured));
  leader_sequence_.start(state.sequence, now);
  faults_ &= ~kStationFaultLeader;
  engage_after_recovery_until_ = now + settings_.link.lost;
  return true;
}

void StationSystem::stop() {
  bringDown(&devices_.link);
  bringDown(devices_.keys);
  bringDown(devices_.mouse);
  bringDown(devices_.leader);
}

StationSystem::Table StationSystem::frameTable() {
  using S = StationSystem;
  return {{
      {"read", 1, 0, 20 * kMicro, &S::readDevices},
      {"mouse", kMouseDivider, 0, 20 * kMicro, &S::mouseInterface},
      {"leader", 1, 0, 50 * kMicro, &S::armInterface},
      {"link", 1, 0, 20 * kMicro, &S::exchange},
      {"write", 1, 0, 20 * kMicro, &S::writeDevices},
  }};
}

ControlMode StationSystem::controlMode() const {
  return settings_.interface == OperatorInterface::kMouse ? mouse_.modes().control() : arm_.modes().control();
}

void StationSystem::restartEpoch() {
  ++epoch_;
  if (settings_.interface == OperatorInterface::kMouse) {
    mouse_.restartOffset();
  } else {
    arm_.anchor(leader_data_.oMtip);
  }
}

void StationSystem::readDevices(hal::Nanoseconds now) {
  faults_now_ = 0;
  const hal::Nanoseconds elapsed = last_tick_ < 0 ? kTick : now - last_tick_;
  last_tick_ = now;
  dt_ = std::clamp(hal::toSeconds(elapsed), kMinStep, kMaxStep);
  if (!watches_started_) {
    leader_sequence_.start(leader_state_.sequence, now);
    supervisor_.start(now);
    engage_started_ = now;
    watches_started_ = true;
  }
  // The overrun policy (the robot's) where a torque loop depends on it: paced by the leader arm, a
  // tick is late while the arm kept its pace (its state ids advanced by more than one: the loop
  // missed its cycles). The mouse station's deadline loop has no arm to answer: its lateness is
  // the executive's timing report, and the robot judges the commands' freshness on its clock.
  const std::uint64_t previous_sequence = leader_state_.sequence;
  if (devices_.leader) {
    const bool ok = devices_.leader->read(leader_state_) == hal::Status::kOk && leader_state_.faults == 0 &&
                    leader_sequence_.update(leader_state_.sequence, now, settings_.stale_timeout) &&
                    now - leader_state_.stamp <= settings_.stale_timeout && finite(leader_state_.q) &&
                    finite(leader_state_.dq);
    fault(ok, kStationFaultLeader);
    leader_ok_ = ok;
  }
  const bool source_kept_pace = devices_.leader && leader_ok_ && leader_state_.sequence > previous_sequence + 1;
  fault(overruns_.update(elapsed, source_kept_pace), kStationFaultOverrun);
  engage_key_ = false;
  if (devices_.keys) {
    const bool ok = devices_.keys->read(key_state_) == hal::Status::kOk && key_state_.faults == 0 &&
                    plausibleStamp(key_state_.stamp, last_key_stamp_, now);
    if (ok && key_state_.stamp != 0) last_key_stamp_ = key_state_.stamp;
    fault(ok, kStationFaultKeys);
    if (!ok) key_state_.held = 0;
    engage_key_ = keys_[hal::kKeyEngage].update(key_state_.isHeld(hal::kKeyEngage), hal::toSeconds(now));
  }
}

void StationSystem::mouseInterface(hal::Nanoseconds now) {
  if (settings_.interface != OperatorInterface::kMouse) return;
  const bool ok = devices_.mouse->read(mouse_state_) == hal::Status::kOk && mouse_state_.faults == 0 &&
                  plausibleStamp(mouse_state_.stamp, last_mouse_stamp_, now);
  if (ok && mouse_state_.stamp != 0) last_mouse_stamp_ = mouse_state_.stamp;
  mouse_ok_ = ok;
  fault(ok, kStationFaultMouse);
  // The operator's input counts only while engaged: otherwise the mouse is ignored.
  const bool use = ok && engaged();
  const double t = hal::toSeconds(now);
  ModeRequest request;
  request.toggle_control = mouse_buttons_[0].update(use && mouse_state_.buttons[0], t);
  request.toggle_motion = mouse_buttons_[1].update(use && mouse_state_.buttons[1], t);
  const Vec6 axes = use ? Vec6(fromArray(mouse_state_.axes)) : Vec6::Zero();
  if (mouse_.sample(axes, request).entered_manipulation) ++epoch_;
}

void StationSystem::armInterface(hal::Nanoseconds now) {
  if (settings_.interface != OperatorInterface::kArm) return;
  // The model only from a state that can be trusted: on one that cannot (not finite, stale), the
  // leader is gravity compensated at its last good pose, not given the last torque again.
  if (leader_ok_) {
    updateModel(model_, leader_data_, toVec(leader_state_.q), toVec(leader_state_.dq));
    computeCoriolisMatrix(model_, leader_data_);
    computeOperationalCoriolis(leader_data_);
  }
  const double t = hal::toSeconds(now);
  ModeRequest request;
  const bool use = engaged();
  request.select_locomotion = keys_[hal::kKeyLocomotion].update(use && key_state_.isHeld(hal::kKeyLocomotion), t);
  request.select_manipulation =
      keys_[hal::kKeyManipulation].update(use && key_state_.isHeld(hal::kKeyManipulation), t);
  request.toggle_motion = keys_[hal::kKeyMotionMode].update(use && key_state_.isHeld(hal::kKeyMotionMode), t);
  if (arm_.update(leader_data_, request, dt_).entered_manipulation) ++epoch_;
  // With the link lost or the station's own input faulty the leader is gravity compensated.
  const bool safe = operator_state_ == hal::LinkState::kLost || (faults_now_ | faults_) != 0;
  const VecN& wanted = safe ? leader_data_.g : arm_.leaderTorque();
  const VecN& tau = leader_safety_.apply(wanted, dt_);
  fault(leader_safety_.fault() == TorqueFault::kNone, kStationFaultTorque);
  copyTo(leader_command_.tau, tau);
  leader_command_.sequence = leader_state_.sequence;
}

void StationSystem::exchange(hal::Nanoseconds now) {
  fault(mouse_ok_, kStationFaultMouse);  // the newest sample's verdict holds between samples
  const bool fresh = devices_.link.receive(status_) == hal::Status::kOk;
  // Start-up's engagement counts from the robot's first status: a robot that comes up later than
  // the station (its bring-up takes a while) still finds it pending.
  if (fresh && !have_status_) engage_started_ = now;
  have_status_ = have_status_ || fresh;
  const bool confirmed = have_status_ && status_.robot_state == hal::LinkState::kLive && status_.epoch == epoch_;
  const hal::LinkState own = supervisor_.update(now, fresh, (faults_now_ | faults_) == 0, confirmed);
  // The engagement ends when the robot confirms it and the station's own view is live as well, in
  // one tick: were the flag dropped while the station still showed awaiting, the robot would see
  // a station that is neither live nor engaging, and stop.
  if (confirmed && own == hal::LinkState::kLive) engage_pending_ = false;
  // An engagement the robot has not confirmed lapses T2 after it began, or as soon as the station's
  // view of the link is lost (before the robot's first status, start-up's waits for it).
  if (engage_pending_ && have_status_ && (own == hal::LinkState::kLost || now - engage_started_ > settings_.link.lost)) {
    engage_pending_ = false;
  }
  // The robot may need re-engaging though the station saw no gap (its own fault, its own gap).
  const bool robot_waits = have_status_ && !engage_pending_ && status_.robot_state != hal::LinkState::kLive;
  operator_state_ = own == hal::LinkState::kLive && robot_waits ? status_.robot_state : own;
  // The robot waits for an engage, or is in its safe state on faults an engage may recover (it
  // says which in its fault bits; one that needs a person is not offered).
  const bool robot_recoverable = (status_.faults & kRecoverableFaults) != 0 && (status_.faults & kFaultNeedsPerson) == 0;
  const bool can_engage = operator_state_ == hal::LinkState::kAwaitingEngage ||
                          (robot_waits && (status_.robot_state == hal::LinkState::kAwaitingEngage || robot_recoverable));
  // An engage on a faulted leader asks for its recovery first (between ticks); the same press then
  // engages the robot once the station may, within T2.
  if (engage_key_ && devices_.leader && (faults_ & kStationFaultLeader) != 0) recovery_wanted_ = true;
  const bool recovered_engage = now <= engage_after_recovery_until_;
  if ((engage_key_ || recovered_engage) && can_engage && !engage_pending_) {
    engage_after_recovery_until_ = -1;
    restartEpoch();
    engage_pending_ = true;
    engage_started_ = now;
  }

  const bool mouse = settings_.interface == OperatorInterface::kMouse;
  const ModeManager& modes = mouse ? mouse_.modes() : arm_.modes();
  hal::LinkCommand& c = command_;
  c.control_mode = toByte(modes.control());
  c.motion_mode = toByte(modes.motion());
  c.interface = mouse ? hal::LinkInterface::kMouse : hal::LinkInterface::kArm;
  // Engaging only while the station hears the robot (it has, and its view is fresh): the robot
  // follows no station that does not hear it, so neither the flag nor the state says engaging then.
  const bool hears = have_status_ && own != hal::LinkState::kHolding && own != hal::LinkState::kLost;
  const bool engaging = engage_pending_ && hears;
  c.flags = engaging ? std::uint8_t{hal::kLinkFlagEngage} : std::uint8_t{0};
  c.epoch = epoch_;
  packPose(mouse ? mouse_.offset() : arm_.offset(), c.offset_position, c.offset_quaternion);
  copyTo(c.twist, mouse ? mouse_.twist() : arm_.twist());
  const bool drive = engaged();
  copyTo(c.base_twist, drive ? Vec3(mouse ? mouse_.baseTwist() : arm_.baseTwist()) : Vec3::Zero());
  c.station_state = engaging ? hal::LinkState::kAwaitingEngage : operator_state_;
  fault(devices_.link.send(c) == hal::Status::kOk, kStationFaultLink);
}

void StationSystem::writeDevices(hal::Nanoseconds) {
  if (devices_.leader) fault(devices_.leader->write(leader_command_) == hal::Status::kOk, kStationFaultWrite);
  faults_ = faults_now_;
  faults_seen_ |= faults_now_;
}

}  // namespace teleloco::exec
