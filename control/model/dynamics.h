#pragma once
/// @file dynamics.h
/// Rigid-body dynamics of the chain in the root frame: recursive Newton–Euler, gravity,
/// Coriolis/centrifugal terms, the composite-rigid-body inertia matrix and its factorisation.
/// All require forwardKinematics(model, data, q) at the configuration of interest; none
/// allocates. Joint friction and damping are not part of these rigid-body terms.

#include "control/model/data.h"
#include "control/model/model.h"

namespace teleloco {

/// Inverse dynamics τ = H(q) q̈ + C(q, q̇) q̇ + g(q) [N·m] into data.tau.
void rnea(const Model& model, Data& data, const VecN& qd, const VecN& qdd);

/// Gravity torque g(q) [N·m] into data.g, from the subtree masses (O(n)).
void computeGravity(const Model& model, Data& data);

/// Coriolis and centrifugal torque C(q, q̇) q̇ [N·m] into data.c.
void computeCoriolisTorque(const Model& model, Data& data, const VecN& qd);

/// Joint-space inertia matrix H(q) [kg·m²] into data.H (composite rigid bodies).
void computeInertiaMatrix(const Model& model, Data& data);

/// Cholesky factor of H, H⁻¹, and J H⁻¹ into data.H_chol, data.Hinv, data.JHinv. H of a valid
/// model is always positive definite; should it not be (corrupt state), data.H_factorized is
/// false and H⁻¹ is the last good one. Requires computeInertiaMatrix and computeJacobian.
void factorizeInertia(Data& data);

/// The Coriolis matrix C(q, q̇) into data.C, the factorisation for which Ḣ − 2C is
/// skew-symmetric, with C q̇ equal to data.c. Requires computeVelocities.
void computeCoriolisMatrix(const Model& model, Data& data);

/// The same factorisation for body angular velocities `omega` and joint-origin velocities
/// `v_joint` given by the caller (as computeVelocities would make them for some q̇), into C.
/// Requires forwardKinematics. With q̇ = e_k it gives ∂H/∂q_k = C + Cᵀ (Ḣ = C + Cᵀ).
void coriolisMatrix(const Model& model, const Data& data, const std::array<Vec3, kDof>& omega,
                    const std::array<Vec3, kDof>& v_joint, MatN& C);

}  // namespace teleloco
