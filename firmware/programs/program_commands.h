#pragma once
/// @file program_commands.h
/// The deployed programs as subcommands of `teleloco`: the robot, the operator's station, the
/// world that stands in for their hardware in hardware-in-the-loop runs, and the UDP impairment
/// relay that stands in for netem between them.

#include "firmware/subcommand.h"

namespace teleloco::cli {

Subcommand addRobotCommand(CLI::App& parent);
Subcommand addStationCommand(CLI::App& parent);
Subcommand addWorldCommand(CLI::App& parent);
Subcommand addRelayCommand(CLI::App& parent);

}  // namespace teleloco::cli
