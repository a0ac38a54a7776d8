// `teleloco station`'s configuration (firmware/programs/program_config; config/hil/station.yaml,
// config/templates/station.yaml), its relative paths resolved against config/hil as the shipped
// files' are. Checks: the loader returns a configuration or refuses with an exception whose
// message names the file; a returned one is accepted by what it configures — the leader arm's
// and the link's settings their validate(), the evdev devices their constructors' checks, and
// the StationSystem its constructor's checks (over fake devices).
#define TELELOCO_FUZZ_TELEOP_RIGS
#include "tests/fuzz/fuzz_support.h"

#include "firmware/programs/program_config.h"
#include "hal/linux/evdev_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace teleloco;
  const std::string source = "fuzz_station.yaml";
  const auto config = fuzz::loadOrRefuse(
      [&] { return programs::parseStationConfig(fuzz::text(data, size), source, fuzz::sourcePath("config/hil")); },
      source);
  if (!config) return 0;
  const Model model = fuzz::modelAt(config->urdf);
  hal::validate(config->leader);
  hal::validate(config->link);
  hal::validate(config->realtime);
  (void)hal::EvdevMouse(config->mouse);  // its constructor's checks (it opens nothing)
  if (config->keyboard) (void)hal::EvdevKeyboard(config->keys);
  test::FakeClock clock;
  test::FakeMouse mouse;
  test::FakeKeyboard keys;
  test::FakeArm leader(clock);
  sim::LoopbackLink link;
  const exec::StationSystem station(model, config->control,
                                    {link.station(), config->keyboard ? &keys : nullptr, &mouse, &leader});
  return 0;
}
