#pragma once
/// @file settings_check.h
/// Start-up validation of WorldSettings against the arm Model.

#include "sim_hal/world/world.h"

namespace teleloco::sim {

/// Throws std::invalid_argument naming the first bad field ("WorldSettings.step: …"): the step
/// must be positive and divide 1 ms (to 1e-12 s); masses, sizes, the wheel geometry and every
/// drive setting positive and finite; the initial configurations inside the model's limits;
/// the model's body masses positive.
void validateWorldSettings(const Model& model, const WorldSettings& settings);

}  // namespace teleloco::sim
