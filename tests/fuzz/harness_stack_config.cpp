// The HQP stack's YAML (control/hqp/stack_config, config/follower_stack.yaml's format; library
// teleloco_hqp_config), read against the Panda model. Checks: the loader returns settings or
// refuses with an exception whose message names the file; returned settings pass the stack's own
// validate(), and the robot (RobotRig) runs on them — three ticks under a live manipulation
// command: follower torque within ±τmax, wheel speeds within limits, every status valid, no
// allocation in the tick.
#define TELELOCO_FUZZ_TELEOP_RIGS
#include "tests/fuzz/fuzz_support.h"

#include "control/hqp/stack_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace teleloco;
  const Model& model = test::pandaModel();
  const std::string source = "fuzz_stack.yaml";
  const std::optional<StackSettings> stack =
      fuzz::loadOrRefuse([&] { return parseStackSettings(fuzz::text(data, size), source, model); }, source);
  if (!stack) return 0;
  FUZZ_CHECK(validate(*stack, model).empty(), "the loaded stack passes validate()");
  exec::RobotSettings settings;
  settings.stack = *stack;
  fuzz::RobotRig rig(settings);
  for (std::uint64_t id = 1; id <= 3; ++id) {
    rig.sendCommand(id);
    rig.tick();
  }
  return 0;
}
