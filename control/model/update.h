#pragma once
/// @file update.h
/// The per-tick model update of a controlled arm, in dependency order.

#include "control/model/data.h"
#include "control/model/model.h"
#include "control/model/operational_space.h"

namespace teleloco {

/// What of the update a tick reads beyond what every tick reads (placements, J, q̇ and the
/// velocities, J̇ q̇, g, C q̇, m and ∇m). The leader's eq. 2 needs the operational space; the
/// follower only what its stack is configured with (TaskStack::modelParts: eq. 16 needs H and
/// m_d). A part left out is not computed, and its fields in Data keep what they held.
struct ModelParts {
  bool inertia = true;                 ///< H, its Cholesky factor, H⁻¹ and J H⁻¹
  bool operational_space = true;       ///< Λ, J̄ and N (computes the inertia too)
  bool dynamic_manipulability = true;  ///< m_d (computes the inertia too)
};

/// The per-tick update at (q, q̇), by default everything: placements, J, J̇ q̇, g, C q̇, H, its
/// Cholesky factor and inverse, Λ, J̄, N, m, ∇m and m_d. The Coriolis matrix C (needed only by
/// the leader's eq. 2) is computeCoriolisMatrix(). Allocation-free and bounded: a fixed
/// sequence of fixed-size operations.
void updateModel(const Model& model, Data& data, const VecN& q, const VecN& qd,
                 const ModelParts& parts = {}, const OperationalSpaceSettings& settings = {});

}  // namespace teleloco
