#include "firmware/programs/program_run.h"

#include <filesystem>
#include <iostream>
#include <system_error>

#include "control/config/config_error.h"
#include "control/model/model_builder.h"
#include "firmware/programs/stop_signal.h"
#include "firmware/subcommand.h"

namespace teleloco::programs {

int runProgram(const char* program, const std::string& out, const std::function<void()>& load,
               const std::function<int()>& run) {
  try {
    load();
  } catch (const ConfigError& e) {
    std::cerr << "teleloco " << program << ": " << e.what() << '\n';
    return cli::kExitBadInput;
  } catch (const ModelError& e) {
    std::cerr << "teleloco " << program << ": " << e.what() << '\n';
    return cli::kExitModelError;
  }
  std::error_code error;
  std::filesystem::create_directories(out, error);
  if (error) {
    std::cerr << "teleloco " << program << ": " << out << ": cannot create the output folder: " << error.message()
              << '\n';
    return cli::kExitBadInput;
  }
  installStopSignals();
  try {
    return run();
  } catch (const std::exception& e) {
    std::cerr << "teleloco " << program << ": " << e.what() << '\n';
    return cli::kExitDeviceError;
  }
}

hal::RealtimeReport prepareRealtime(const char* program, const hal::RealtimeSettings& settings) {
  for (const std::string& missing : hal::checkRealtime(settings, hal::readRealtimeGrants())) {
    std::cerr << "teleloco " << program << ": best-effort real time: " << missing << '\n';
  }
  hal::RealtimeReport report;
  hal::lockMemory(settings, report);
  return report;
}

void enterRealtimeLoop(const char* program, const hal::RealtimeSettings& settings, hal::RealtimeReport& report) {
  hal::scheduleControlThread(settings, (std::string("tl-") + program).c_str(), report);
  std::cerr << "teleloco " << program << ": " << report.describe(settings) << '\n';
}

}  // namespace teleloco::programs
