// `teleloco sim` run as a child process: its outputs, and bad options refused before anything runs.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/firmware/run_program.h"

namespace teleloco::test {
namespace {

std::string freshFolder(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  return dir.string();
}

TEST(SimCommand, WritesTheLogTheMetricsAndThePlots) {
  const std::string out = freshFolder("teleloco_sim_cmd");
  const ProgramResult r = runTeleloco({"sim", "--experiment", "target-selection", "--interface",
                                       "mouse", "--seed", "4", "--time-limit", "5", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("target-selection, mouse interface"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("real time"), std::string::npos);
  std::ifstream json(out + "/metrics.json");
  const nlohmann::json j = nlohmann::json::parse(json);
  EXPECT_EQ(j["experiment"], "target-selection");
  EXPECT_EQ(j["interface"], "mouse");
  EXPECT_EQ(j["seed"], 4);
  EXPECT_NEAR(j["sim_seconds"].get<double>(), 5.0, 0.01);
  EXPECT_TRUE(j["metrics"].contains("score"));
  EXPECT_TRUE(j["timing"].contains("follower"));
  EXPECT_GT(std::filesystem::file_size(out + "/log.csv"), 10'000u);
  for (const char* png : {"/tip_xy.png", "/manipulability.png"}) {
    EXPECT_TRUE(std::filesystem::exists(out + png)) << png << "\n" << r.err;
  }
}

// gnuplot runs without a shell and reads the paths as its own string literals, so a folder with a
// quote and a space in its name gets its plots like any other.
TEST(SimCommand, DrawsThePlotsInAFolderWithAQuoteInItsName) {
  const std::string out = freshFolder("teleloco_sim_o'dd folder");
  const ProgramResult r = runTeleloco({"sim", "--time-limit", "0.5", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("plots not drawn"), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::exists(out + "/manipulability.png")) << r.err;
}

TEST(SimCommand, RefusesBadOptionsBeforeRunning) {
  const std::string out = freshFolder("teleloco_sim_bad");
  const std::vector<std::vector<std::string>> bad = {
      {"sim", "--experiment", "juggling", "--out", out},
      {"sim", "--interface", "keyboard", "--out", out},
      {"sim", "--manipulability", "maybe", "--out", out},
      {"sim", "--bogus", "--out", out},
      {"sim", "--urdf", "/nonexistent.urdf", "--out", out},
      {"sim", "--seed", "minus-one", "--out", out},
  };
  for (const auto& args : bad) {
    const ProgramResult r = runTeleloco(args);
    EXPECT_NE(r.exit_code, 0) << args[1];
    EXPECT_FALSE(r.err.empty()) << args[1];
    EXPECT_FALSE(std::filesystem::exists(out + "/log.csv")) << args[1];
  }
  // A word that is not one of an option's names every name it could have been (CLI11's own
  // message stopped after the first: "Check juggling value in {path-tracking->").
  const std::vector<std::pair<std::vector<std::string>, std::string>> named = {
      {{"sim", "--experiment", "juggling"}, "'juggling' is not one of: path-tracking | target-selection"},
      {{"sim", "--interface", "keyboard"}, "'keyboard' is not one of: arm | mouse"},
      {{"sim", "--initial-mode", "flying"}, "'flying' is not one of: locomotion | manipulation"},
  };
  for (const auto& [args, message] : named) {
    const ProgramResult r = runTeleloco(args);
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace teleloco::test
