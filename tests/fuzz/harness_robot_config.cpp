// `teleloco robot`'s configuration (firmware/programs/program_config; config/hil/robot.yaml,
// config/templates/robot.yaml), its relative paths resolved against config/hil as the shipped
// files' are. Checks: the loader returns a configuration or refuses with an exception whose
// message names the file; a returned one is accepted by what it configures — the stack passes
// validate() against its model, the devices' settings their validate(), the base driver its bus
// load check, and the RobotSystem its constructor's checks (over fake devices).
#define TELELOCO_FUZZ_TELEOP_RIGS
#include "tests/fuzz/fuzz_support.h"

#include "firmware/programs/program_config.h"
#include "sim_hal/devices/memory_can_bus.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace teleloco;
  const std::string source = "fuzz_robot.yaml";
  const auto config = fuzz::loadOrRefuse(
      [&] { return programs::parseRobotConfig(fuzz::text(data, size), source, fuzz::sourcePath("config/hil")); },
      source);
  if (!config) return 0;
  const Model model = fuzz::modelAt(config->urdf);
  FUZZ_CHECK(validate(config->control.stack, model).empty(), "the stack passes validate() against the model");
  hal::validate(config->arm);
  hal::validate(config->link);
  hal::validate(config->realtime);
  test::FakeClock clock;
  sim::MemoryCanBus bus;
  const hal::Cia402Base base(config->base, bus.endpoint(0), clock);  // validate() and the bus load
  test::FakeArm follower(clock);
  test::FakeBase fake_base(clock);
  sim::LoopbackLink link;
  const exec::RobotSystem robot(model, config->control, {follower, fake_base, link.robot()}, fuzz::telemetryRing());
  return 0;
}
