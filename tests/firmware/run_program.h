#pragma once
/// @file run_program.h
/// Runs the built teleloco executable as a child process, the way a user or a script would.

#include <string>
#include <string_view>
#include <vector>

namespace teleloco::test {

struct ProgramResult {
  int exit_code = -1;  ///< -1 if the program did not exit normally
  std::string out;     ///< everything it wrote to stdout
  std::string err;     ///< everything it wrote to stderr
};

/// The command line of `teleloco args...`: the built executable, behind the cross build's
/// emulator (qemu-aarch64-static) when there is one, since the test that runs it is emulated
/// itself and the kernel cannot execute an aarch64 binary.
std::vector<std::string> telelocoCommand(const std::vector<std::string>& args);

/// Runs `teleloco args...` with `input` as its standard input and waits for it. Standard
/// streams go through temporary files, so large outputs cannot dead-lock on a pipe.
ProgramResult runTeleloco(const std::vector<std::string>& args, std::string_view input = {});

}  // namespace teleloco::test
