// The stack's YAML configuration: the shipped file, and every kind of bad value named.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "control/hqp/stack_config.h"
#include "control/model/urdf_loader.h"
#include "tests/support/panda.h"
#include "tests/support/source_dir.h"

namespace teleloco {
namespace {

const std::string kSource = teleloco::test::sourceDir();

std::string shippedConfig() {
  std::ifstream in(kSource + "/config/follower_stack.yaml");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The shipped configuration with `from` replaced by `to`; parsing must fail naming fragment.
void expectConfigError(const std::string& from, const std::string& to, const std::string& fragment) {
  std::string text = shippedConfig();
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  try {
    parseStackSettings(text, "test.yaml", test::pandaModel());
    FAIL() << "accepted: " << to;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("test.yaml: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(StackConfig, TheShippedFileIsThePaperStack) {
  const StackSettings s =
      loadStackSettings(kSource + "/config/follower_stack.yaml", test::pandaModel());
  const StackSettings d = StackSettings::paperDefaults();
  ASSERT_EQ(s.level_count, d.level_count);
  for (int k = 0; k < d.level_count; ++k) {
    const auto l = static_cast<std::size_t>(k);
    ASSERT_EQ(s.levels[l].task_count, d.levels[l].task_count);
    EXPECT_EQ(s.levels[l].damping, d.levels[l].damping);
    for (int t = 0; t < d.levels[l].task_count; ++t) {
      const auto i = static_cast<std::size_t>(t);
      EXPECT_EQ(s.levels[l].tasks[i].kind, d.levels[l].tasks[i].kind);
      EXPECT_EQ(s.levels[l].tasks[i].weight, d.levels[l].tasks[i].weight);
      EXPECT_EQ(s.levels[l].tasks[i].gain, d.levels[l].tasks[i].gain);
      EXPECT_EQ(s.levels[l].tasks[i].ascent_gain, d.levels[l].tasks[i].ascent_gain);
    }
  }
  EXPECT_EQ(s.qdd_max, d.qdd_max);
  EXPECT_EQ(s.dt, d.dt);
  EXPECT_EQ(validate(d, test::pandaModel()), "");
}

TEST(StackConfig, AManipulabilityTaskWithoutAnAscentGainIsEq15AsPrinted) {
  std::string text = shippedConfig();
  const std::string from = ", ascent_gain: 50.0}";
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text = text.substr(0, at) + "}" + text.substr(at + from.size());
  const StackSettings s = parseStackSettings(text, "test.yaml", test::pandaModel());
  EXPECT_EQ(s.levels[1].tasks[1].kind, TaskKind::kManipulability);
  EXPECT_TRUE(std::isinf(s.levels[1].tasks[1].ascent_gain));
}

TEST(StackConfig, BadValuesAreNamed) {
  expectConfigError("dt: 0.001", "", "dt: missing");
  expectConfigError("dt: 0.001", "dt: fast", "dt: 'fast' is not a number");
  expectConfigError("dt: 0.001", "dt: 0.5", "dt must be in (0, 0.1]");
  expectConfigError("[15, 7.5, 10, 12.5, 15, 20, 20]", "[15, 7.5]", "qdd_max: expected a list of 7");
  expectConfigError("[15, 7.5, 10, 12.5, 15, 20, 20]", "[15, 7.5, 10, 12.5, 15, 20, -1]",
                    "qdd_max must be positive");
  expectConfigError("max_iterations: 64", "max_iterations: 0", "max_iterations must be in");
  expectConfigError("max_iterations: 64", "max_iteration: 64", "solver.max_iteration: unknown key");
  const std::string manipulability = "{task: manipulability, weight: 1.0e9, ascent_gain: 50.0}";
  expectConfigError(manipulability, "{task: manipulability, weight: -1}",
                    "task manipulability: weight must be in (0, 1e12]");
  expectConfigError(manipulability, "{task: manipulabilty, weight: 1}",
                    "levels[1].tasks[1].task: unknown task 'manipulabilty'");
  expectConfigError(manipulability, "{task: manipulability, weight: 1.0e9, ascent_gain: 0}",
                    "task manipulability: ascent_gain must be > 0 rad²/s");
  expectConfigError(manipulability, "{task: manipulability, weight: 1.0e9, ascent_gain: .inf}",
                    "levels[1].tasks[1].ascent_gain: must be finite");
  expectConfigError("{task: joint_range, gain: 0.2, weight: 1.0}",
                    "{task: joint_range, gain: 0.2, weight: 1.0, ascent_gain: 5}",
                    "levels[1].tasks[0].ascent_gain: only a manipulability task has an ascent_gain");
  expectConfigError("{task: regularisation, weight: 1.0}",
                    "{task: regularisation, weight: 1.0, gain: 2}",
                    "levels[2].tasks[0].gain: a regularisation task has no gain");
  expectConfigError("{task: clik_pose, gain: 20.0, weight: 1.0}", "{task: clik_pose, weight: 1.0}",
                    "levels[0].tasks[0].gain: missing");
  expectConfigError("{task: joint_range, gain: 0.2, weight: 1.0}",
                    "{task: posture, gain: 1.0, weight: 1.0, posture: [0, 0, 0, 0, 0, 0, 0]}",
                    "posture is outside the joint limits");
  expectConfigError("levels:", "levels: [", "not valid YAML");
  try {
    loadStackSettings("/nonexistent.yaml", test::pandaModel());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent.yaml: cannot open"), std::string::npos);
  }
}

}  // namespace
}  // namespace teleloco
