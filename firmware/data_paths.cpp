#include "firmware/data_paths.h"

#include <filesystem>
#include <system_error>

namespace teleloco::cli {

std::string shippedFile(const std::string& relative) {
  std::error_code error;
  const std::filesystem::path exe = std::filesystem::canonical("/proc/self/exe", error);
  if (!error) {
    const std::filesystem::path installed = exe.parent_path().parent_path() / "share/teleloco" / relative;
    if (std::filesystem::exists(installed, error)) return installed.string();
  }
  return std::string(TELELOCO_SOURCE_DIR) + "/" + relative;
}

}  // namespace teleloco::cli
