#pragma once
/// @file model_command.h
/// `teleloco model`: evaluates the robot model at given (q, q̇) and prints the quantities a
/// controller tick reads (pose, Jacobian, dynamics, indices) as one JSON object per line.

#include "firmware/subcommand.h"

namespace teleloco::cli {

/// Adds the `model` subcommand to parent.
Subcommand addModelCommand(CLI::App& parent);

}  // namespace teleloco::cli
