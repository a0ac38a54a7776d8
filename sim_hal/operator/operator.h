#pragma once
/// @file operator.h
/// The synthetic operator of the experiments: one human model (perception with a reaction
/// delay → decision → intermittent minimum-jerk hand plan) acting on one interface through an
/// actuation adapter — a hand-handle spring-damper on the leader arm, or axis counts and buttons
/// on the 3D mouse. It perceives only the world's ground truth, delayed.

#include <array>
#include <cstdint>
#include <memory>

#include "control/interfaces/leader_arm.h"
#include "control/interfaces/motion_axis_processor.h"
#include "control/interfaces/mouse_mapping.h"
#include "sim_hal/operator/operator_settings.h"
#include "sim_hal/world/scene.h"
#include "sim_hal/world/truth.h"

namespace teleloco::sim {

enum class InterfaceKind : unsigned char { kArm, kMouse };

/// Key bits of the arm interface (held while set; a press must be held ≥ 20 ms).
inline constexpr std::uint8_t kKeySelectLocomotion = 1U << 0U;
inline constexpr std::uint8_t kKeySelectManipulation = 1U << 1U;
inline constexpr std::uint8_t kKeyToggleMotion = 1U << 2U;

struct OperatorAction {
  std::array<double, 6> mouse_axes{};   ///< raw counts (x, y, z, rx, ry, rz), ±full scale
  std::array<bool, 2> mouse_buttons{};  ///< held: 0 toggles control mode, 1 motion mode
  std::uint8_t keys_held = 0;           ///< kKey… bits
  Vec6 hand_wrench = Vec6::Zero();      ///< force [N] at the handle origin, torque [N·m]; W
};

/// What a trained user knows of its device (the same values the controller uses).
struct DeviceKnowledge {
  MotionAxisSettings mouse_axes;
  MouseMappingSettings mouse_mapping;
  HandleVelocityPlanner handle_planner;
  Mat3 alignment = Mat3::Identity();  ///< leader root frame → W increments (eq. 4)
  double scale = 1.0;
  /// How far the leader's handle trails the hand that pulls it in manipulation [s]: the handle
  /// is the leader's inertia and joint damping, gravity-compensated only, on the end of the
  /// hand's compliant grasp (OperatorSettings::hand_stiffness, hand_damping). It is not zero:
  /// in the ODE world the handle trails the hand by 65–72 ms through a dip (z), 20–40 ms
  /// laterally; a trained user has felt it, as a mouse user knows its filter's lag.
  double handle_lag = 0.065;
};

class Operator {
 public:
  virtual ~Operator() = default;
  /// One tick (1 ms) with the truth after the last physics step; allocation-free.
  virtual const OperatorAction& act(const WorldTruth& truth) = 0;
  virtual bool finished() const = 0;
};

/// Experiment 2: drive to the table, switch to manipulation, draw 5 turns, stop.
std::unique_ptr<Operator> makePathTrackingOperator(InterfaceKind kind,
                                                   const OperatorSettings& settings,
                                                   const DeviceKnowledge& device,
                                                   const SceneLayout& layout);
/// Experiment 1: switch to manipulation, then touch targets for trial_duration. conveyor: the
/// one the referee updates; it must outlive the operator.
std::unique_ptr<Operator> makeTargetSelectionOperator(InterfaceKind kind,
                                                      const OperatorSettings& settings,
                                                      const DeviceKnowledge& device,
                                                      const SceneLayout& layout,
                                                      const Conveyor& conveyor);

}  // namespace teleloco::sim
