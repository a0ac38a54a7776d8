#pragma once
/// @file program_commands.h
/// The deployed programs as subcommands of `teleloco`: the robot, the operator's station and the
/// world that stands in for their hardware in hardware-in-the-loop runs.

#include "firmware/subcommand.h"

namespace teleloco::cli {

Subcommand addRobotCommand(CLI::App& parent);
Subcommand addStationCommand(CLI::App& parent);
Subcommand addWorldCommand(CLI::App& parent);

}  // namespace teleloco::cli
