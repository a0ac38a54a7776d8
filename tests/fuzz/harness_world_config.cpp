// `teleloco world`'s configuration (firmware/programs/program_config; config/hil/world.yaml,
// config/templates/world.yaml), its relative paths resolved against config/hil as the shipped
// files' are. Checks: the loader returns a configuration or refuses with an exception whose
// message names the file; a returned one is accepted by what it configures — both arm servers'
// settings their validate(), the drive emulator its constructor's checks — and its experiment
// variants are within their documented ranges.
#include "tests/fuzz/fuzz_support.h"

#include "firmware/programs/program_config.h"
#include "sim_hal/devices/cia402_drives.h"
#include "sim_hal/devices/memory_can_bus.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace teleloco;
  const std::string source = "fuzz_world.yaml";
  const auto config = fuzz::loadOrRefuse(
      [&] { return programs::parseWorldConfig(fuzz::text(data, size), source, fuzz::sourcePath("config/hil")); },
      source);
  if (!config) return 0;
  sim::validate(config->follower_arm);
  sim::validate(config->leader_arm);
  sim::MemoryCanBus bus;
  sim::IdealWheels wheels;
  const sim::Cia402Drives drives(bus.endpoint(0), wheels, config->drives);
  FUZZ_CHECK(config->time.time_scale > 0.0 && config->time.time_scale <= 1.0, "time_scale in (0, 1]");
  FUZZ_CHECK(config->path_turns > 0.0 && config->path_turns <= 5.0, "path_turns in (0, 5]");
  FUZZ_CHECK(config->target_seconds > 0.0 && config->target_seconds <= 60.0, "target_seconds in (0, 60]");
  FUZZ_CHECK(config->approach_scale > 0.0 && config->approach_scale <= 1.0, "approach_scale in (0, 1]");
  FUZZ_CHECK(config->connect_timeout > 0.0 && std::isfinite(config->connect_timeout), "a finite connect timeout");
  return 0;
}
