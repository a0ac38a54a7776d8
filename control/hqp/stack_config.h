#pragma once
/// @file stack_config.h
/// Start-up loading of StackSettings from YAML (yaml-cpp). Throws ConfigError naming the file,
/// the key and the problem (missing, wrong type, out of range, unknown); never call it per tick.

#include <string>

#include "control/config/config_error.h"
#include "control/hqp/stack.h"

namespace teleloco {

/// Reads the file at path. The model supplies the joint limits the posture is checked against.
StackSettings loadStackSettings(const std::string& path, const Model& model);

/// The same from YAML text; `source` names it in messages.
StackSettings parseStackSettings(const std::string& yaml, const std::string& source,
                                 const Model& model);

}  // namespace teleloco
