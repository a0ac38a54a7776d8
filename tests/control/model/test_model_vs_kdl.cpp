// teleloco's kinematics and dynamics against KDL on the same URDF, at 1 000 random states.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "control/model/dynamics.h"
#include "control/model/kinematics.h"
#include "control/model/update.h"
#include "control/model/urdf_loader.h"
#include "tests/support/kdl_reference.h"
#include "tests/support/random_states.h"
#include "tests/support/source_dir.h"

namespace teleloco {
namespace {

constexpr int kConfigurations = 1000;
constexpr double kRelative = 1e-9;

const std::string kPanda = std::string(teleloco::test::sourceDir()) + "/models/panda/panda.urdf";

/// ‖a − b‖ ≤ 1e-9 ‖b‖ (with a floor for quantities that are zero, like C q̇ at rest).
template <typename A, typename B>
testing::AssertionResult agrees(const A& a, const B& b, double floor = 1e-9) {
  const double error = (a - b).norm();
  const double bound = kRelative * std::max(b.norm(), floor);
  if (error <= bound) return testing::AssertionSuccess();
  return testing::AssertionFailure() << "error " << error << " > " << bound << "\nteleloco:\n"
                                     << a << "\nKDL:\n" << b;
}

/// The Panda with every joint axis tilted off its frame's z axis (a different arm, same format):
/// exercises the general-axis path of the kinematics, which the Panda itself never takes.
std::string tiltedAxesModel() {
  std::ifstream in(kPanda);
  std::ostringstream text;
  text << in.rdbuf();
  std::string urdf = text.str();
  const char* axes[] = {"0.6 0 0.8", "0 1 0", "1 0 0", "0 -0.8 0.6",
                        "0.48 0.6 0.64", "0 0 -1", "-1 0 0"};
  std::size_t at = 0;
  for (const char* axis : axes) {
    at = urdf.find("<axis xyz=\"0 0 1\"/>", at);
    urdf.replace(at, 19, std::string("<axis xyz=\"") + axis + "\"/>");
  }
  const std::string path = testing::TempDir() + "/tilted_axes.urdf";
  std::ofstream(path) << urdf;
  return path;
}

struct Case {
  const char* name;
  bool tilted;
  Vec3 gravity;
};

class ModelVsKdl : public testing::TestWithParam<Case> {};

TEST_P(ModelVsKdl, AgreesOnRandomStates) {
  const Vec3 gravity = GetParam().gravity;
  const std::string urdf = GetParam().tilted ? tiltedAxesModel() : kPanda;
  const Model model = loadUrdfModel(urdf, {"panda_link0", "panda_link8", gravity});
  test::KdlReference kdl(urdf, "panda_link0", "panda_link8", gravity);
  test::RandomStates random(model, 2024);
  Data data;
  test::KdlResult ref;
  for (int s = 0; s < kConfigurations; ++s) {
    const VecN q = random.q();
    const VecN qd = random.qd();
    updateModel(model, data, q, qd);
    kdl.compute(q, qd, ref);
    SCOPED_TRACE(testing::Message() << "q = " << q.transpose() << ", qd = " << qd.transpose());
    ASSERT_TRUE(agrees(data.oMtip.p, ref.tip.p));
    ASSERT_TRUE(agrees(data.oMtip.R, ref.tip.R));
    ASSERT_TRUE(agrees(data.J, ref.J));
    ASSERT_TRUE(agrees(data.Jdot_qd, ref.Jdot_qd));
    ASSERT_TRUE(agrees(data.g, ref.g));
    ASSERT_TRUE(agrees(data.c, ref.c));
    ASSERT_TRUE(agrees(data.H, ref.H));

    const VecN qdd = random.symmetric(5.0);
    rnea(model, data, qd, qdd);
    ASSERT_TRUE(agrees(data.tau, kdl.inverseDynamics(q, qd, qdd)));
  }
}

TEST(ModelVsKdlFrames, EveryLinkFrame) {
  const Model model = loadUrdfModel(kPanda);
  test::KdlReference kdl(kPanda, "panda_link0", "panda_link8", model.gravity);
  ASSERT_EQ(kdl.segmentCount(), kDof + 1);  // seven revolute segments and the fixed flange
  test::RandomStates random(model, 99);
  Data data;
  for (int s = 0; s < kConfigurations; ++s) {
    const VecN q = random.q();
    forwardKinematics(model, data, q);
    for (int i = 0; i < kDof; ++i) {
      const Pose ref = kdl.segmentPose(q, i);
      ASSERT_TRUE(agrees(data.oMi[static_cast<std::size_t>(i)].p, ref.p)) << "link " << i + 1;
      ASSERT_TRUE(agrees(data.oMi[static_cast<std::size_t>(i)].R, ref.R)) << "link " << i + 1;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, ModelVsKdl,
                         testing::Values(Case{"Panda", false, Vec3(0, 0, -9.81)},
                                         Case{"PandaTiltedGravity", false, Vec3(1.5, -2.0, -9.0)},
                                         Case{"TiltedAxes", true, Vec3(0, 0, -9.81)}),
                         [](const testing::TestParamInfo<Case>& c) { return c.param.name; });

}  // namespace
}  // namespace teleloco
