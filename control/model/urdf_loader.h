#pragma once
/// @file urdf_loader.h
/// Start-up loading of a Model from a URDF file with urdfdom. Allocates and throws ModelError
/// with a message naming the file and what is wrong; never call it from the loop.

#include <string>

#include "control/model/model.h"
#include "control/model/model_builder.h"

namespace teleloco {

struct UrdfChainOptions {
  std::string root_link;  ///< empty: the URDF's root link
  std::string tip_link;   ///< empty: the URDF's only leaf link (an error if there are several)
  Vec3 gravity = Vec3(0.0, 0.0, -9.81);  ///< in the root link's frame [m/s²]
};

/// Reads the chain from root to tip out of the URDF file at path.
ChainDescription readUrdfChain(const std::string& path, const UrdfChainOptions& options = {});

/// readUrdfChain followed by buildModel.
Model loadUrdfModel(const std::string& path, const UrdfChainOptions& options = {});

}  // namespace teleloco
