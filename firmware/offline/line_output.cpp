#include "firmware/offline/line_output.h"

#include <iostream>

#include "firmware/subcommand.h"

namespace teleloco::cli {

bool writeLine(std::string_view prefix, const std::string& line) {
  std::cout << line << '\n' << std::flush;
  if (!std::cout) std::cerr << prefix << "cannot write to standard output\n";
  return static_cast<bool>(std::cout);
}

int finishLines(std::string_view prefix, std::size_t rejected) {
  if (std::cin.bad()) {
    std::cerr << prefix << "cannot read standard input\n";
    return kExitBadInput;
  }
  if (rejected != 0) {
    std::cerr << prefix << rejected << " input line(s) were rejected\n";
    return kExitBadInput;
  }
  return kExitOk;
}

}  // namespace teleloco::cli
