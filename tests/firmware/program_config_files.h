#pragma once
// What the program configuration tests share: where the shipped files are, and text helpers.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "hal/time.h"
#include "tests/support/source_dir.h"

namespace teleloco::programs {

inline const std::string kSource = teleloco::test::sourceDir();
inline const std::string kHil = kSource + "/config/hil";
inline const std::string kTemplates = kSource + "/config/templates";
inline constexpr hal::Nanoseconds kMs = hal::kMillisecond;

inline std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// text with its first `from` replaced by `to` (which must be there).
inline void replaceOnce(std::string& text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
}

inline std::string canonical(const std::string& path) { return std::filesystem::weakly_canonical(path).string(); }

}  // namespace teleloco::programs
