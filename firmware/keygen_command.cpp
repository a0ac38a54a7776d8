#include "firmware/keygen_command.h"

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <memory>
#include <string>

#include "hal/linux/link_key.h"

namespace teleloco::cli {

Subcommand addKeygenCommand(CLI::App& parent) {
  CLI::App* app = parent.add_subcommand("keygen", "write a new key for the station-robot link (mode 0600)");
  auto path = std::make_shared<std::string>();
  app->add_option("file", *path, "where to write it; an existing file is never overwritten")->required();
  return {app, [path] {
            try {
              hal::writeNewLinkKey(*path);
            } catch (const std::exception& e) {
              std::cerr << "teleloco keygen: " << e.what() << '\n';
              return kExitBadInput;
            }
            std::cout << "teleloco keygen: wrote " << *path
                      << " (mode 0600); name it as link.key_file at both ends, the same file on both\n";
            return kExitOk;
          }};
}

}  // namespace teleloco::cli
