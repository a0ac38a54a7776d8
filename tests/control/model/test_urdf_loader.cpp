// Loading the project's Panda model, and every way a bad model must fail at start-up with a
// message naming the file and the problem.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "control/model/urdf_loader.h"
#include "tests/support/source_dir.h"

namespace teleloco {
namespace {

const std::string kPanda = std::string(teleloco::test::sourceDir()) + "/models/panda/panda.urdf";

std::string pandaText() {
  std::ifstream in(kPanda);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Writes text to a file in the test's temporary folder and returns its path.
std::string writeModel(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + "/" + name + ".urdf";
  std::ofstream(path) << text;
  return path;
}

/// The Panda URDF with the first occurrence of `from` replaced by `to`.
std::string pandaWith(const std::string& from, const std::string& to) {
  std::string text = pandaText();
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  return text;
}

/// Loading must fail with a message that names the file and contains every fragment.
void expectLoadError(const std::string& name, const std::string& text,
                     const std::vector<std::string>& fragments, UrdfChainOptions options = {}) {
  const std::string path = writeModel(name, text);
  try {
    loadUrdfModel(path, options);
    FAIL() << name << ": loading succeeded";
  } catch (const ModelError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    for (const std::string& f : fragments) EXPECT_NE(what.find(f), std::string::npos) << what;
  }
}

TEST(UrdfLoader, LoadsThePandaChain) {
  const Model model = loadUrdfModel(kPanda, {"panda_link0", "panda_link8"});
  EXPECT_EQ(model.root_link, "panda_link0");
  EXPECT_EQ(model.tip_link, "panda_link8");
  EXPECT_EQ(model.joint_names[0], "panda_joint1");
  EXPECT_EQ(model.joint_names[6], "panda_joint7");
  EXPECT_EQ(model.link_names[3], "panda_link4");
  EXPECT_DOUBLE_EQ(model.q_min(3), -3.0718);
  EXPECT_DOUBLE_EQ(model.q_max(5), 3.7525);
  EXPECT_DOUBLE_EQ(model.qd_max(4), 2.61);
  EXPECT_DOUBLE_EQ(model.tau_max(0), 87.0);
  EXPECT_DOUBLE_EQ(model.tau_max(6), 12.0);
  EXPECT_DOUBLE_EQ(model.body[1].mass, 0.646926);
  // The fixed flange joint (0.107 m) becomes the tip offset.
  EXPECT_TRUE(model.last_to_tip.p.isApprox(Vec3(0, 0, 0.107)));
  EXPECT_TRUE(model.gravity.isApprox(Vec3(0, 0, -9.81)));
}

TEST(UrdfLoader, DefaultsToTheRootAndTheOnlyLeaf) {
  const Model model = loadUrdfModel(kPanda);
  EXPECT_EQ(model.root_link, "panda_link0");
  EXPECT_EQ(model.tip_link, "panda_link8");
}

TEST(UrdfLoader, TakesGravityFromTheCaller) {
  const Model model = loadUrdfModel(kPanda, {"", "", Vec3(0, 9.81, 0)});
  EXPECT_TRUE(model.gravity.isApprox(Vec3(0, 9.81, 0)));
}

TEST(UrdfLoader, LumpsMassFixedToAMovingLink) {
  // A 1 kg point-like payload fixed 0.1 m past the flange joins body 7.
  const std::string payload =
      "<link name=\"payload\"><inertial><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><mass value=\"1\"/>"
      "<inertia ixx=\"1e-4\" ixy=\"0\" ixz=\"0\" iyy=\"1e-4\" iyz=\"0\" izz=\"1e-4\"/></inertial>"
      "</link><joint name=\"payload_joint\" type=\"fixed\"><parent link=\"panda_link8\"/>"
      "<child link=\"payload\"/><origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/></joint></robot>";
  const std::string path = writeModel("payload", pandaWith("</robot>", payload));
  const Model bare = loadUrdfModel(kPanda);
  const Model loaded = loadUrdfModel(path, {"panda_link0", "payload"});
  const BodyInertia& b = loaded.body[6];
  EXPECT_NEAR(b.mass, bare.body[6].mass + 1.0, 1e-12);
  const Vec3 expected_com = (bare.body[6].mass * bare.body[6].com + Vec3(0, 0, 0.207)) / b.mass;
  EXPECT_TRUE(b.com.isApprox(expected_com, 1e-12));
  EXPECT_TRUE(loaded.last_to_tip.p.isApprox(Vec3(0, 0, 0.207)));
}

TEST(UrdfLoaderErrors, MissingFile) {
  try {
    loadUrdfModel("/nonexistent/robot.urdf");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/robot.urdf: cannot open"),
              std::string::npos)
        << e.what();
  }
}

TEST(UrdfLoaderErrors, BrokenXml) {
  expectLoadError("broken_xml", pandaWith("</robot>", "<link name=\"x\">"), {"not a valid URDF"});
}

TEST(UrdfLoaderErrors, UnknownLink) {
  expectLoadError("unknown_link", pandaText(), {"no link named 'hand'"}, {"", "hand"});
}

TEST(UrdfLoaderErrors, NoPathFromRootToTip) {
  // panda_link3 is not above panda_link2: the walk up from link2 never meets it.
  expectLoadError("no_path", pandaText(), {"no path from root link 'panda_link3'"},
                  {"panda_link3", "panda_link2"});
}

TEST(UrdfLoaderErrors, ALinkThatIsItsOwnParentIsALoop) {
  // urdfdom accepts it; the walk up from the tip would go round for ever (found by fuzzing).
  expectLoadError("self_parent", pandaWith("<parent link=\"panda_link2\"/>\n    <child link=\"panda_link3\"/>",
                                           "<parent link=\"panda_link3\"/>\n    <child link=\"panda_link3\"/>"),
                  {"form a loop"}, {"panda_link0", "panda_link8"});
}

TEST(UrdfLoaderErrors, WrongNumberOfMovingJoints) {
  expectLoadError("six_joints", pandaText(), {"has 6 moving joints", "exactly 7"},
                  {"panda_link0", "panda_link6"});
}

TEST(UrdfLoaderErrors, NonRevoluteJoint) {
  expectLoadError("prismatic",
                  pandaWith("name=\"panda_joint3\" type=\"revolute\"",
                            "name=\"panda_joint3\" type=\"prismatic\""),
                  {"'panda_joint3'", "'prismatic'"});
  expectLoadError("continuous",
                  pandaWith("name=\"panda_joint5\" type=\"revolute\"",
                            "name=\"panda_joint5\" type=\"continuous\""),
                  {"'panda_joint5'", "'continuous'"});
}

TEST(UrdfLoaderErrors, MissingLimits) {
  // urdfdom itself refuses a revolute joint without <limit>; its reason is carried over.
  expectLoadError("no_limit",
                  pandaWith("<limit lower=\"-1.7628\" upper=\"1.7628\" effort=\"87.0\" "
                            "velocity=\"2.175\"/>",
                            ""),
                  {"panda_joint2", "limits"});
}

TEST(UrdfLoaderErrors, EmptyRangeAndZeroVelocity) {
  expectLoadError("empty_range", pandaWith("lower=\"-1.7628\" upper=\"1.7628\"",
                                           "lower=\"1.7628\" upper=\"-1.7628\""),
                  {"'panda_joint2'", "empty position range"});
  expectLoadError("zero_velocity", pandaWith("velocity=\"2.61\"", "velocity=\"0\""),
                  {"'panda_joint5'", "velocity limit"});
}

TEST(UrdfLoaderErrors, MissingInertial) {
  std::string text = pandaText();
  const auto start = text.find("<inertial>", text.find("<link name=\"panda_link3\">"));
  const auto end = text.find("</inertial>", start) + std::string("</inertial>").size();
  text.erase(start, end - start);
  expectLoadError("no_inertial", text, {"'panda_link3'", "no <inertial>"});
}

TEST(UrdfLoaderErrors, NonPositiveMass) {
  expectLoadError("zero_mass", pandaWith("<mass value=\"3.587895\"/>", "<mass value=\"0\"/>"),
                  {"'panda_link4'", "non-positive mass"});
  expectLoadError("negative_mass",
                  pandaWith("<mass value=\"3.587895\"/>", "<mass value=\"-1\"/>"),
                  {"'panda_link4'", "non-positive mass"});
}

TEST(UrdfLoaderErrors, NonPositiveInertia) {
  expectLoadError("negative_inertia", pandaWith("ixx=\"0.025853\"", "ixx=\"-0.025853\""),
                  {"'panda_link4'", "not positive definite"});
  // Positive moments that no real body can have: 0.001 + 0.001 < 0.1.
  expectLoadError("triangle",
                  pandaWith("ixx=\"0.037242\" ixy=\"-0.004761\" ixz=\"-0.011396\" "
                            "iyy=\"0.036155\" iyz=\"-0.012805\" izz=\"0.01083\"",
                            "ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.001\" iyz=\"0\" "
                            "izz=\"0.1\""),
                  {"'panda_link3'", "triangle inequality"});
}

TEST(UrdfLoaderErrors, SeveralLeavesNeedATip) {
  const std::string extra =
      "<link name=\"camera\"/><joint name=\"camera_joint\" type=\"fixed\">"
      "<parent link=\"panda_link0\"/><child link=\"camera\"/></joint></robot>";
  expectLoadError("two_leaves", pandaWith("</robot>", extra), {"2 leaf links", "camera"});
}

}  // namespace
}  // namespace teleloco
