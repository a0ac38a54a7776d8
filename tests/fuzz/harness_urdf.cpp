// URDF loading and model building (control/model/urdf_loader, model_builder; library
// teleloco_urdf): the input is the URDF file's text, loaded from a scratch file as the programs
// load theirs. Checks: the loader builds a model or refuses with an exception whose message says
// why, naming the file; a built model keeps buildModel's promises — seven unit axes,
// ordered finite position limits, positive finite velocity and effort limits, finite damping,
// every body with a positive finite mass and finite inertia, finite placements — and the
// per-tick model update at mid-range (at rest, and at the velocity limits) gives finite
// kinematics, gravity and inertia.
#include "tests/fuzz/fuzz_support.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "control/model/update.h"
#include "control/model/urdf_loader.h"

namespace {

using namespace teleloco;

const std::string& scratchPath() {
  static const std::string path =
      (std::filesystem::temp_directory_path() / ("teleloco-fuzz-" + std::to_string(::getpid()) + ".urdf")).string();
  return path;
}

bool finitePose(const Pose& pose) { return pose.R.allFinite() && pose.p.allFinite(); }

void checkModel(const Model& m) {
  FUZZ_CHECK(m.gravity.allFinite() && finitePose(m.last_to_tip), "finite gravity and tip placement");
  for (int i = 0; i < kDof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    FUZZ_CHECK(finitePose(m.parent_to_joint[k]), "finite joint placements");
    FUZZ_CHECK(std::abs(m.axis[k].norm() - 1.0) < 1e-9, "unit joint axes");
    FUZZ_CHECK(std::isfinite(m.q_min(i)) && std::isfinite(m.q_max(i)) && m.q_min(i) < m.q_max(i),
               "ordered finite position limits");
    FUZZ_CHECK(std::isfinite(m.qd_max(i)) && m.qd_max(i) > 0.0, "positive finite velocity limits");
    FUZZ_CHECK(std::isfinite(m.tau_max(i)) && m.tau_max(i) > 0.0, "positive finite effort limits");
    FUZZ_CHECK(std::isfinite(m.damping(i)), "finite joint damping");
    const BodyInertia& b = m.body[k];
    FUZZ_CHECK(std::isfinite(b.mass) && b.mass > 0.0 && b.com.allFinite() && b.inertia.allFinite(),
               "every moved body with a positive finite mass and a finite inertia");
  }
}

void checkUpdate(const Model& m, const VecN& qd) {
  Data data;
  updateModel(m, data, 0.5 * (m.q_min + m.q_max), qd);
  FUZZ_CHECK(finitePose(data.oMtip) && data.J.allFinite(), "finite kinematics at mid-range");
  FUZZ_CHECK(data.g.allFinite() && data.H.allFinite(), "finite gravity and inertia at mid-range");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = scratchPath();
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                 static_cast<std::streamsize>(size));
  const std::optional<Model> model = fuzz::loadOrRefuse([&] { return loadUrdfModel(path); }, path);
  if (!model) return 0;
  checkModel(*model);
  checkUpdate(*model, VecN::Zero());
  checkUpdate(*model, model->qd_max);
  return 0;
}
