#pragma once
/// @file modes.h
/// The operator's modes (paper Sec. II-A): what the interface drives, and how.

namespace teleloco {

enum class ControlMode : unsigned char { kLocomotion, kManipulation };
enum class MotionMode : unsigned char { kTranslation, kRotation };

}  // namespace teleloco
