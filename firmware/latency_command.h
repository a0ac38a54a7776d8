#pragma once
/// @file latency_command.h
/// `teleloco latency [--seconds N] [--priority P] [--cpu C]`: the 1 kHz loop's wake-up latency
/// and tick times on this machine (the robot's and the station's real work, the simulated world
/// as their data, the wall clock), printed cyclictest-style and beside cyclictest's own run.

#include "firmware/subcommand.h"

namespace teleloco::cli {

Subcommand addLatencyCommand(CLI::App& parent);

}  // namespace teleloco::cli
