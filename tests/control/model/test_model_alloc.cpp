// The per-tick model path must not touch the heap.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "control/model/dynamics.h"
#include "control/model/kinematics.h"
#include "control/model/operational_space.h"
#include "control/model/update.h"
#include "control/model/urdf_loader.h"
#include "tests/support/alloc_guard.h"
#include "tests/support/random_states.h"
#include "tests/support/source_dir.h"

namespace teleloco {
namespace {

TEST(AllocationGuard, CountsAllocations) {
  // The guard must see an allocation, or a zero below would prove nothing.
  test::AllocationGuard guard;
  auto p = std::make_unique<int>(3);
  std::vector<double> v(10);
  EXPECT_EQ(guard.count(), 2u);
}

TEST(ModelAllocation, TenThousandFullUpdatesAllocateNothing) {
  const Model model = loadUrdfModel(std::string(teleloco::test::sourceDir()) + "/models/panda/panda.urdf");
  auto data = std::make_unique<Data>();
  test::RandomStates random(model, 11);
  std::vector<VecN> qs, qds;
  for (int i = 0; i < 100; ++i) {
    qs.push_back(random.q());
    qds.push_back(random.qd());
  }
  qs.push_back(VecN::Zero());  // singular: the damped branches run too
  qds.push_back(VecN::Zero());

  double checksum = 0.0;
  test::AllocationGuard guard;
  for (int i = 0; i < 10000; ++i) {
    const VecN& q = qs[static_cast<std::size_t>(i) % qs.size()];
    const VecN& qd = qds[static_cast<std::size_t>(i) % qds.size()];
    updateModel(model, *data, q, qd);
    computeCoriolisMatrix(model, *data);
    computeOperationalCoriolis(*data);
    rnea(model, *data, qd, qd);
    checksum += data->m + data->tau(0) + data->C_X(0, 0);
  }
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_TRUE(std::isfinite(checksum));
}

}  // namespace
}  // namespace teleloco
