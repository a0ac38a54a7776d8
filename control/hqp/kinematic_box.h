#pragma once
/// @file kinematic_box.h
/// The paper's kinematic constraints (eq. 17) on the joint velocity command, combined into one
/// box per tick that is never empty and keeps every joint able to stop before its position
/// limits with the available deceleration (so a joint slows down near a limit instead of freezing
/// or overshooting).

#include <array>

#include "control/model/model.h"

namespace teleloco {

/// Joint limits the HQP honours: positions and velocities from the model, accelerations from
/// the configuration (URDF has no acceleration limits).
struct KinematicLimits {
  VecN q_min;    ///< [rad]
  VecN q_max;    ///< [rad]
  VecN qd_max;   ///< symmetric velocity limit [rad/s]
  VecN qdd_max;  ///< symmetric acceleration limit [rad/s²], > 0
};

/// KinematicLimits from a model's position and velocity limits and the given accelerations.
KinematicLimits kinematicLimits(const Model& model, const VecN& qdd_max);

/// Which rule set the box of a joint came from.
enum class BoxSource : unsigned char {
  kAll,           ///< position, braking, velocity and acceleration bounds together
  kNoAcceleration,  ///< the acceleration bound conflicted (the joint was already too fast
                    ///< for its braking distance): position safety kept, acceleration relaxed
  kOutsideLimits,   ///< the joint is outside its position range: it may only head back
};

struct VelocityBox {
  VecN lower = VecN::Zero();  ///< [rad/s]
  VecN upper = VecN::Zero();  ///< [rad/s]
  std::array<BoxSource, kDof> source{};
};

/// The box for the velocity command q̇(t) given the measured q(t − Δt) and the previous command
/// q̇(t − Δt), both per eq. 17, with Δt = dt [s] > 0:
///   position   q_min ≤ q + q̇ Δt ≤ q_max,
///   braking    q̇ Δt + q̇² / (2 q̈max) ≤ distance to the limit it moves towards,
///   velocity   |q̇| ≤ q̇max,
///   acceleration |q̇ − q̇(t − Δt)| ≤ q̈max Δt.
/// The braking bound is viable: if the previous command lay in its box, this box is not empty.
/// If it is anyway (a state from outside, e.g. at start-up), the acceleration bound gives way.
void kinematicVelocityBox(const KinematicLimits& limits, const VecN& q, const VecN& qd_previous,
                          double dt, VelocityBox& box);

/// Largest velocity [rad/s] towards a limit at distance d ≥ 0 [rad] that still allows a stop
/// before it after one step of dt at that velocity and braking at deceleration a.
double brakingVelocity(double distance, double deceleration, double dt);

}  // namespace teleloco
