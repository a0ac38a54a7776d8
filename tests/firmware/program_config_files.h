#pragma once
// What the program configuration tests share: where the shipped files are, and text helpers.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "hal/linux/link_key.h"
#include "hal/time.h"
#include "tests/support/source_dir.h"

namespace teleloco::programs {

inline const std::string kSource = teleloco::test::sourceDir();
inline const std::string kHil = kSource + "/config/hil";
inline const std::string kTemplates = kSource + "/config/templates";
inline constexpr hal::Nanoseconds kMs = hal::kMillisecond;

/// The HIL set-up's link key (config/hil/*.yaml name link.key beside them; never committed):
/// written once, as toolchain/hil-run.sh does, if it is not there yet.
inline bool ensureHilKey() {
  const std::string path = kHil + "/link.key";
  if (!std::filesystem::exists(path)) {
    try {
      hal::writeNewLinkKey(path);
    } catch (const std::exception&) {
      // Another test process wrote it first: it exists now, or the next read says why not.
    }
  }
  return true;
}
inline const bool kHilKeyReady = ensureHilKey();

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

/// A template's text, its key file (a machine's /etc/teleloco/link.key) the HIL set-up's.
inline std::string templateText(const std::string& file) {
  std::string text = readText(kTemplates + "/" + file);
  const std::string shipped = "key_file: /etc/teleloco/link.key";
  const auto at = text.find(shipped);
  if (at != std::string::npos) text.replace(at, shipped.size(), "key_file: " + kHil + "/link.key");
  return text;
}

inline std::string canonical(const std::string& path) { return std::filesystem::weakly_canonical(path).string(); }

}  // namespace teleloco::programs
