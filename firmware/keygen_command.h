#pragma once
/// @file keygen_command.h
/// `teleloco keygen FILE`: writes a new pre-shared key for the station–robot link (docs/protocols.md
/// §4.7, docs/deployment.md), mode 0600; never overwrites. Copy the same file to both ends.

#include "firmware/subcommand.h"

namespace teleloco::cli {

Subcommand addKeygenCommand(CLI::App& parent);

}  // namespace teleloco::cli
