#pragma once
// A tiny kinematic stand-in for the controller, the HAL and the ODE world, so that the
// operator can be run closed-loop in its own tests: the follower's tip goes where the
// interface's reference says (through a short lag), the base integrates the limited twist, and
// the leader's handle is a point mass held at its pivot by the impedance in locomotion and free
// in manipulation. The real interfaces' pipelines (motion axis processor, mappings, mode
// manager, handle planner, eq. 4) are used as they are.

#include <cmath>

#include "control/base/mecanum.h"
#include "control/interfaces/debounced_button.h"
#include "control/interfaces/leader_arm.h"
#include "control/interfaces/mode_manager.h"
#include "control/interfaces/mouse_teleoperation.h"
#include "control/interfaces/operator_reference.h"
#include "sim_hal/operator/operator.h"

namespace teleloco::sim::test {

inline Mat3 yawMatrix(double yaw) {
  return Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
}

/// The follower's tip at q0 in the arm's root frame (flange pointing down, q7 = 0.785).
inline Pose tipInRoot() {
  Pose tip;
  tip.R = yawMatrix(-0.785) * Vec3(1.0, -1.0, -1.0).asDiagonal();
  tip.p = Vec3(0.552, 0.0, 0.292);
  return tip;
}

class KinematicRig {
 public:
  KinematicRig(InterfaceKind kind, const SceneLayout& layout, const DeviceKnowledge& device)
      : kind_(kind),
        device_(device),
        limiter_(MecanumGeometry{}, BaseLimits{}),
        mouse_(device.mouse_axes, device.mouse_mapping, 0.02),
        map_(device.alignment, device.scale),
        robot_(ReferenceBounds{1.0, 3.0}) {
    base_ = layout.base_start;
    mount_ = layout.arm_mount;
    tip_in_base_ = mount_ * tipInRoot();
    truth_.leader_root = layout.leader_root;
    pivot_root_ = tipInRoot();  // the leader stands in the same posture
    handle_ = layout.leader_root * pivot_root_;
    tip_ = basePose() * tip_in_base_;
    reference_ = tip_;
    robot_.anchor(tip_);
    fill(Vec3::Zero());
  }

  const WorldTruth& truth() const { return truth_; }
  ControlMode mode() const { return modes_.control(); }

  /// One millisecond with the operator's action.
  void step(const OperatorAction& action) {
    const Pose tip_before = tip_;
    Vec3 desired_twist = Vec3::Zero();
    if (kind_ == InterfaceKind::kMouse) {
      if (button_.update(action.mouse_buttons[0], t_)) toggle_pending_ = true;
      if (tick_ % 20 == 0) {  // the controller samples the mouse at 50 Hz
        Vec6 counts;
        for (int i = 0; i < 6; ++i) counts(i) = action.mouse_axes[static_cast<std::size_t>(i)];
        ModeRequest request;
        request.toggle_control = toggle_pending_;
        toggle_pending_ = false;
        if (mouse_.sample(counts, request).entered_manipulation) robot_.anchor(tip_);
      }
      mode_ = mouse_.modes().control();
      desired_twist = mouse_.baseTwist();
      if (mode_ == ControlMode::kManipulation) {
        reference_ = robot_.update(OffsetFrame::kAnchorTip, mouse_.offset(), mouse_.twist(), tip_).pose;
      }
    } else {
      ModeRequest request;
      request.select_locomotion =
          key_loco_.update((action.keys_held & kKeySelectLocomotion) != 0, t_);
      request.select_manipulation =
          key_manip_.update((action.keys_held & kKeySelectManipulation) != 0, t_);
      const Pose root = truth_.leader_root;
      const ModeChange change = modes_.update(request);
      if (change.entered_manipulation) {
        map_.anchor(root.inverse() * handle_);
        robot_.anchor(tip_);
      }
      mode_ = modes_.control();
      // The handle: a 2 kg point mass; the impedance holds it at the pivot in locomotion.
      Vec3 force = action.hand_wrench.head<3>() - 2.0 * handle_velocity_;
      const Vec3 pivot_w = root.act(pivot_root_.p);
      if (mode_ == ControlMode::kLocomotion) {
        force += -400.0 * (handle_.p - pivot_w) - 40.0 * handle_velocity_;
      }
      handle_velocity_ += force / 2.0 * kDt;
      handle_.p += handle_velocity_ * kDt;
      const Vec3 in_root = root.R.transpose() * (handle_.p - pivot_w);
      if (mode_ == ControlMode::kLocomotion) {
        desired_twist = device_.handle_planner.twist(in_root);
      } else {
        reference_ = robot_.update(OffsetFrame::kRoot, map_.update(root.inverse() * handle_), Vec6::Zero(), tip_).pose;
      }
    }
    // Base: limited twist in the base frame, integrated in W.
    const Vec3 twist =
        limiter_.update(mode_ == ControlMode::kLocomotion ? desired_twist : Vec3::Zero(), kDt);
    const Vec3 v_world(std::cos(base_.z()) * twist.x() - std::sin(base_.z()) * twist.y(),
                       std::sin(base_.z()) * twist.x() + std::cos(base_.z()) * twist.y(),
                       twist.z());
    base_ += v_world * kDt;
    if (mode_ == ControlMode::kManipulation) {
      // The tip follows its reference through a 50 ms lag.
      tip_.p += (reference_.p - tip_.p) * (kDt / 0.05);
      tip_.R = reference_.R;
      tip_in_base_ = basePose().inverse() * tip_;
    } else {
      tip_ = basePose() * tip_in_base_;
    }
    t_ += kDt;
    ++tick_;
    truth_.follower_tip_twist.head<3>() = (tip_.p - tip_before.p) / kDt;
    fill(v_world);
  }

 private:
  static constexpr double kDt = 1e-3;

  Pose basePose() const {
    Pose p;
    p.R = yawMatrix(base_.z());
    p.p = Vec3(base_.x(), base_.y(), 0.0);
    return p;
  }

  void fill(const Vec3& base_twist_w) {
    truth_.time = t_;
    truth_.follower_tip = tip_;
    truth_.base_pose = base_;
    truth_.base_twist = base_twist_w;
    truth_.arm_root = basePose() * mount_;
    truth_.handle = handle_;
    truth_.handle_twist.head<3>() = handle_velocity_;
  }

  InterfaceKind kind_;
  DeviceKnowledge device_;
  BaseTwistLimiter limiter_;
  MouseTeleoperation mouse_;
  HandleToFollower map_;
  OperatorReference robot_;  ///< the robot's half of eqs. 1 and 4
  ModeManager modes_;
  DebouncedButton button_;
  DebouncedButton key_loco_;
  DebouncedButton key_manip_;
  bool toggle_pending_ = false;
  ControlMode mode_ = ControlMode::kLocomotion;
  WorldTruth truth_;
  Vec3 base_ = Vec3::Zero();
  Pose mount_;
  Pose tip_in_base_;
  Pose tip_;
  Pose reference_;
  Pose pivot_root_;
  Pose handle_;
  Vec3 handle_velocity_ = Vec3::Zero();
  double t_ = 0.0;
  long tick_ = 0;
};

}  // namespace teleloco::sim::test
