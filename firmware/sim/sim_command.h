#pragma once
/// @file sim_command.h
/// `teleloco sim`: the whole teleoperation system in the lockstep simulation, running one of the
/// paper's two experiments (Sec. III) with one interface; writes log.csv, metrics.json and the
/// plots into --out and prints a summary table. With no arguments: path tracking with the arm.

#include "firmware/subcommand.h"

namespace teleloco::cli {

Subcommand addSimCommand(CLI::App& parent);

}  // namespace teleloco::cli
