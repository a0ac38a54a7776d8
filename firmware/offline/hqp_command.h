#pragma once
/// @file hqp_command.h
/// `teleloco hqp`: solves hierarchical QPs read as JSON lines from standard input with the
/// controller's own solver, one JSON answer per line, for checking and tuning it offline.

#include "firmware/subcommand.h"

namespace teleloco::cli {

/// Adds the `hqp` subcommand to parent.
Subcommand addHqpCommand(CLI::App& parent);

}  // namespace teleloco::cli
