#pragma once
/// @file data_paths.h
/// Where teleloco finds the files it ships (the model, the stack, the configuration templates)
/// when the command line names none: installed, they are in <prefix>/share/teleloco beside
/// <prefix>/bin/teleloco; run from a build folder, in the source tree the build came from.

#include <string>

namespace teleloco::cli {

/// The shipped file at `relative` ("models/panda/panda.urdf"): <prefix>/share/teleloco/relative
/// if this executable is installed and it is there, else the source tree's.
std::string shippedFile(const std::string& relative);

}  // namespace teleloco::cli
