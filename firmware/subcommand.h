#pragma once
/// @file subcommand.h
/// What a subcommand of the teleloco program hands to main: main parses the command line once and
/// runs the subcommand that was selected.

#include <functional>

namespace CLI {
class App;
}  // namespace CLI

namespace teleloco::cli {

/// Exit codes shared by every subcommand (CLI11 reports its own parse errors with its own codes).
inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 1;    ///< a malformed argument or input line
inline constexpr int kExitModelError = 2;  ///< the robot model could not be loaded
inline constexpr int kExitDeviceError = 3; ///< a device could not be opened, configured or brought up

struct Subcommand {
  CLI::App* app = nullptr;   ///< owned by the parent App; parsed() tells whether it was selected
  std::function<int()> run;  ///< returns the exit code
};

}  // namespace teleloco::cli
