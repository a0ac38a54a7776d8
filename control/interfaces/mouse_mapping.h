#pragma once
/// @file mouse_mapping.h
/// What the 3D mouse's filtered, dominant-axis command δx_d (signed percent) becomes (paper
/// Sec. II-A-1): the "velocity planner" for the base, and the end-effector increment of eq. 1.

#include "control/interfaces/modes.h"
#include "control/model/types.h"

namespace teleloco {

struct MouseMappingSettings {
  Vec3 base_max = operatorBaseMaximum();  ///< v_x, v_y [m/s], ω_z [rad/s] at 100 %
  double step_translation = 0.004;      ///< EE translation per 50 Hz sample at 100 % [m]
  double step_rotation = 0.02;          ///< EE rotation per sample at 100 % [rad]
};

/// Empty if usable, else what is wrong.
const char* validate(const MouseMappingSettings& settings);

/// Velocity planner: (v_x, v_y, ω_z) of the base from δx_d = [p_x, p_y, ε_z, 0, 0, 0] [%].
Vec3 baseTwistFromMouse(const Vec6& dx_percent, const MouseMappingSettings& settings);

/// ^{EE_{k-1}}T_{EE_k} of eq. 1: translation δp and rotation R_x(δε_x) R_y(δε_y) R_z(δε_z),
/// scaled from δx_d [%] by the maximum steps.
Pose endEffectorIncrement(const Vec6& dx_percent, const MouseMappingSettings& settings);

/// R_x(a) R_y(b) R_z(c).
Mat3 rotationXYZ(const Vec3& angles);

}  // namespace teleloco
