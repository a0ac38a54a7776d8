#pragma once
/// @file panda.h
/// The project's Panda model, loaded once per test program.

#include <string>

#include "control/model/urdf_loader.h"
#include "tests/support/source_dir.h"

namespace teleloco::test {

inline std::string pandaUrdfPath() {
  return std::string(teleloco::test::sourceDir()) + "/models/panda/panda.urdf";
}

inline const Model& pandaModel() {
  static const Model model = loadUrdfModel(pandaUrdfPath());
  return model;
}

}  // namespace teleloco::test
