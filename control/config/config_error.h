#pragma once
/// @file config_error.h
/// The one error of start-up configuration: "<file>: <key>: <reason>", thrown before anything
/// starts (never in the loop).

#include <stdexcept>

namespace teleloco {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace teleloco
