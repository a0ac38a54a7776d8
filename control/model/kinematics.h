#pragma once
/// @file kinematics.h
/// Position and velocity kinematics of the chain. Free functions on (Model, Data): they write
/// only into Data and never allocate.

#include "control/model/data.h"
#include "control/model/model.h"

namespace teleloco {

/// Placements of every body and of the tip, joint axes, centres of mass and body inertias in
/// the root frame at configuration q [rad]. Every other algorithm starts from this state.
void forwardKinematics(const Model& model, Data& data, const VecN& q);

/// Tip geometric Jacobian into data.J: rows linear then angular velocity, root frame, reference
/// point at the tip origin. Requires forwardKinematics.
void computeJacobian(Data& data);

/// Body angular velocities, joint-origin velocities, the tip twist, J̇ and J̇ q̇ for joint
/// velocity qd [rad/s]. Requires forwardKinematics and computeJacobian.
void computeVelocities(Data& data, const VecN& qd);

/// ∂J/∂q_k, the partial derivative of the tip Jacobian with respect to joint k (0-based), in
/// closed form. Requires forwardKinematics and computeJacobian.
Jacobian jacobianPartialDerivative(const Data& data, int k);

}  // namespace teleloco
