#pragma once
/// @file update.h
/// The per-tick model update of a controlled arm, in dependency order.

#include "control/model/data.h"
#include "control/model/model.h"
#include "control/model/operational_space.h"

namespace teleloco {

/// Everything a tick of the follower or leader controller reads from the model at (q, q̇):
/// placements, J, J̇ q̇, g, C q̇, H, its Cholesky factor and inverse, Λ, J̄, N, m, ∇m and m_d.
/// The Coriolis matrix C (needed only by the leader's eq. 2) is computeCoriolisMatrix().
/// Allocation-free and bounded: a fixed sequence of fixed-size operations.
void updateModel(const Model& model, Data& data, const VecN& q, const VecN& qd,
                 const OperationalSpaceSettings& settings = {});

}  // namespace teleloco
