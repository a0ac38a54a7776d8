#pragma once
/// @file modes.h
/// The operator's modes (paper Sec. II-A): what the interface drives, and how.

#include "control/model/types.h"

namespace teleloco {

enum class ControlMode : unsigned char { kLocomotion, kManipulation };
enum class MotionMode : unsigned char { kTranslation, kRotation };

/// The base twist either interface commands at full deflection in locomotion: v_x, v_y [m/s],
/// ω_z [rad/s] (the default of both, so that switching interfaces keeps the base's pace).
inline Vec3 operatorBaseMaximum() { return Vec3(0.5, 0.5, 0.6); }

}  // namespace teleloco
