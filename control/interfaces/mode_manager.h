#pragma once
/// @file mode_manager.h
/// The one mode manager both interfaces share: the control mode (locomotion / manipulation) and
/// the motion mode (translation / rotation), switched by button or key presses at any moment.
/// It reports what changed, so that each pipeline can make the switch bumpless.

#include "control/interfaces/modes.h"

namespace teleloco {

struct ModeRequest {
  bool toggle_control = false;  ///< a press of the mouse's control button
  bool toggle_motion = false;   ///< a press of the mouse's motion button
  bool select_locomotion = false;    ///< a key that selects the mode outright
  bool select_manipulation = false;
};

struct ModeChange {
  bool entered_locomotion = false;
  bool entered_manipulation = false;
  bool motion_changed = false;
};

class ModeManager {
 public:
  explicit ModeManager(ControlMode control = ControlMode::kLocomotion,
                       MotionMode motion = MotionMode::kTranslation)
      : control_(control), motion_(motion) {}

  ModeChange update(const ModeRequest& request) {
    ModeChange change;
    ControlMode next = control_;
    if (request.toggle_control) {
      next = control_ == ControlMode::kLocomotion ? ControlMode::kManipulation
                                                  : ControlMode::kLocomotion;
    }
    if (request.select_locomotion) next = ControlMode::kLocomotion;
    if (request.select_manipulation) next = ControlMode::kManipulation;
    if (next != control_) {
      control_ = next;
      change.entered_locomotion = next == ControlMode::kLocomotion;
      change.entered_manipulation = next == ControlMode::kManipulation;
    }
    if (request.toggle_motion) {
      motion_ = motion_ == MotionMode::kTranslation ? MotionMode::kRotation : MotionMode::kTranslation;
      change.motion_changed = true;
    }
    return change;
  }

  ControlMode control() const { return control_; }
  MotionMode motion() const { return motion_; }

 private:
  ControlMode control_;
  MotionMode motion_;
};

}  // namespace teleloco
