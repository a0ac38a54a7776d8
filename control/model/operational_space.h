#pragma once
/// @file operational_space.h
/// Operational-space quantities of the tip (Khatib 1987, the paper's eqs. 2–3).

#include "control/model/data.h"

namespace teleloco {

/// How Λ is regularised near singularities: J H⁻¹ Jᵀ + λ² I is inverted, with
/// λ² = max_damping · (1 − m / threshold)² while the manipulability m is below threshold and 0
/// above it, so Λ stays bounded and changes smoothly as the arm approaches a singularity.
struct OperationalSpaceSettings {
  double manipulability_threshold = 0.02;  ///< m below which damping starts [m³/rad³]
  double max_damping = 1e-3;               ///< λ² reached at m = 0 [(1/kg) and 1/(kg·m²)]
};

/// Λ, the dynamically consistent inverse J̄ = H⁻¹ Jᵀ Λ and the torque nullspace projector
/// N = I − Jᵀ Λ J H⁻¹ into data. Requires factorizeInertia and computeManipulability.
void computeOperationalSpace(Data& data, const OperationalSpaceSettings& settings = {});

/// The operational-space Coriolis matrix C_X = Λ (J H⁻¹ C − J̇) J̄ into data.C_X, so that
/// C_X ẋ is the Coriolis force of eq. 2 for a tip velocity ẋ. Requires computeOperationalSpace,
/// computeVelocities and computeCoriolisMatrix.
void computeOperationalCoriolis(Data& data);

}  // namespace teleloco
