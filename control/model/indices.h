#pragma once
/// @file indices.h
/// Performance indices of the paper (Sec. II-C, eqs. 8, 9, 11, 16).

#include "control/model/data.h"
#include "control/model/model.h"

namespace teleloco {

/// Manipulability m = sqrt(det(J Jᵀ)) (eq. 11) and its analytic gradient ∂m/∂q into data.m and
/// data.grad_m. The gradient is m · ⟨(J Jᵀ)⁻¹ J, ∂J/∂q_k⟩ with ∂J/∂q_k in closed form
/// (jacobianPartialDerivative), reduced to O(n) prefix and suffix sums. Where J Jᵀ is
/// numerically singular both are zero. Requires computeJacobian.
void computeManipulability(Data& data);

/// ⟨W, ∂J/∂q_k⟩ for every k, from the closed form of ∂J/∂q_k in O(n). Requires computeJacobian.
VecN jacobianDerivativeContraction(const Data& data, const Jacobian& W);

/// Dynamic manipulability m_d = sqrt(det(J (H Hᵀ)⁻¹ Jᵀ)) (eq. 16) into data.m_dyn.
/// Requires factorizeInertia.
void computeDynamicManipulability(Data& data);

/// ∂m_d/∂q, analytic: with B = J H⁻¹ and W = (B Bᵀ)⁻¹ B,
/// ∂m_d/∂q_k = m_d (⟨W H⁻¹, ∂J/∂q_k⟩ − ⟨Bᵀ W H⁻¹, ∂H/∂q_k⟩), and ∂H/∂q_k = C_k + C_kᵀ with C_k
/// the Coriolis matrix at q̇ = e_k. About seven Coriolis matrices' work: for the optional
/// dynamic-manipulability task, not the default per-tick update. Requires
/// computeDynamicManipulability (and so factorizeInertia).
VecN dynamicManipulabilityGradient(const Model& model, const Data& data);

/// Joint velocity index Ψ = Σ q̇_i² / q̇max_i (eq. 9) [rad/s].
double jointVelocityIndex(const Model& model, const VecN& qd);

/// Normalised joint range deviation (q_i − q̄_i) / (½ (q_max,i − q_min,i)) per joint, where q̄ is
/// the mid-range (or a postural target). 0 at q̄, ±1 at a limit when q̄ is mid-range. The paper's
/// eq. 8 divides by q_max; the half range keeps joints whose limits do not straddle zero (the
/// Panda's joint 4) on the same scale.
VecN jointRangeDeviation(const Model& model, const VecN& q, const VecN& q_bar);

/// The mid-range configuration ½ (q_min + q_max).
VecN midRange(const Model& model);

/// Joint range availability: the squared norm of jointRangeDeviation (eq. 8).
double jointRangeAvailability(const Model& model, const VecN& q, const VecN& q_bar);

}  // namespace teleloco
