#include "smg/demand_game/lifting.hpp"

#include <gtest/gtest.h>

#include "smg/util/error.hpp"

namespace smg {
namespace {

RenewableChain chain() { return RenewableChain({5, 6}, {1, 0}, {{{0.5, 0.5}, {0.5, 0.5}}}); }

Population storage_users(std::int32_t cmax) {
  Population p;
  p.theta = {1.0, 1.2};
  p.dmin = {0, 1};
  p.dmax = {4, 3};
  p.bmax = {2, 0};
  p.cmax = {6, cmax};
  p.initial_storage = {1, 0};
  return p;
}

TEST(Lifting, LiftedActionConsumesEverythingAndIsFeasibleAtEveryStorageLevel) {
  const Population p = storage_users(3);
  ASSERT_NO_THROW(require_liftable(p, chain()));
  EXPECT_TRUE(has_storage(p));
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::int32_t d = p.dmin[i]; d <= p.dmax[i]; ++d)
      for (std::int32_t b = 0; b <= p.bmax[i]; ++b) {
        const StorageAction a = lifted_action(d, deliverable_units(p.storage_physics(i), b));
        EXPECT_EQ(a.demand, d);
        EXPECT_EQ(a.consumption, d + b);  // storage after the stage: b + d − c = 0
        EXPECT_GE(a.consumption, b + d - p.bmax[i]);
        EXPECT_LE(a.consumption, p.cmax[i]);
      }
}

TEST(Lifting, RefusesUsersWhoCannotConsumeDemandPlusStorage) {
  try {
    require_liftable(storage_users(2), chain());
    FAIL() << "accepted cmax = 2 < dmax + bmax = 3";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("user 2 has cmax = 2 < dmax + bmax = 3 + 0"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace smg
