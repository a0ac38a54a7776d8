/// @file teleloco_main.cpp
/// The teleloco program: one executable, one subcommand per tool. A new subcommand is a file
/// with an add...Command(CLI::App&) function and one entry in `commands` below.

#include <CLI/CLI.hpp>
#include <array>
#include <exception>
#include <iostream>

#include "firmware/keygen_command.h"
#include "firmware/latency_command.h"
#include "firmware/offline/hqp_command.h"
#include "firmware/offline/model_command.h"
#include "firmware/programs/program_commands.h"
#include "firmware/sim/sim_command.h"
#include "firmware/subcommand.h"

int main(int argc, char** argv) {
  CLI::App app{"teleloco: reconfigurable tele-locomanipulation controller", "teleloco"};
  app.set_version_flag("--version", "teleloco " TELELOCO_VERSION);
  app.require_subcommand(1);
  const std::array commands = {teleloco::cli::addModelCommand(app),
                               teleloco::cli::addHqpCommand(app),
                               teleloco::cli::addSimCommand(app),
                               teleloco::cli::addLatencyCommand(app),
                               teleloco::cli::addRobotCommand(app),
                               teleloco::cli::addStationCommand(app),
                               teleloco::cli::addWorldCommand(app),
                               teleloco::cli::addRelayCommand(app),
                               teleloco::cli::addKeygenCommand(app)};

  CLI11_PARSE(app, argc, argv);

  try {
    for (const teleloco::cli::Subcommand& command : commands) {
      if (command.app->parsed()) return command.run();
    }
  } catch (const std::exception& e) {
    // Subcommands report expected failures themselves; this is the last resort for the rest.
    std::cerr << "teleloco: " << e.what() << '\n';
  }
  return teleloco::cli::kExitBadInput;
}
