#include "smg/model/population.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

#include "smg/util/error.hpp"

namespace smg {
namespace {

// Without storage: no battery (bmax = b¹ = 0, battery keys at their defaults), everything
// else as it was, own generation included; physics that are then all defaults are dropped
// (as from_groups represents a population without any).
TEST(Population, WithoutStorageKeepsEverythingButTheBatteries) {
  UserGroup sun;  // a battery with losses and own generation
  sun.count = 2;
  sun.theta = {1.5};
  sun.dmax = 2;
  sun.bmax = 3;
  sun.cmax = 4;
  sun.initial_storage = 1;
  sun.physics.charge_efficiency = 0.9;
  sun.physics.generation_share = 0.5;
  sun.key = "users[0]";
  UserGroup lossy = sun;  // the same battery, no own generation
  lossy.count = 1;
  lossy.physics.generation_share.reset();
  lossy.physics.standing_loss = 0.1;
  lossy.key = "users[1]";
  UserGroup plain;  // no battery at all
  plain.theta = {0.7};
  plain.dmin = 1;
  plain.dmax = 3;
  plain.key = "users[2]";
  const Population before = Population::from_groups({sun, lossy, plain});
  const Population after = before.without_storage();
  ASSERT_EQ(after.size(), 4u);
  EXPECT_EQ(after.bmax, std::vector<std::int32_t>(4, 0));
  EXPECT_EQ(after.initial_storage, std::vector<std::int32_t>(4, 0));
  EXPECT_EQ(after.theta, before.theta);
  EXPECT_EQ(after.dmin, before.dmin);
  EXPECT_EQ(after.dmax, before.dmax);
  EXPECT_EQ(after.cmax, before.cmax);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_TRUE(after.storage_physics(i).ideal_storage()) << i;
    EXPECT_EQ(after.storage_physics(i).generation_share, before.storage_physics(i).generation_share) << i;
  }
  EXPECT_EQ(after.physics.size(), 2u) << "own generation 0.5, and none (the other two groups merged)";

  UserGroup battery_only = lossy;
  battery_only.physics.charge_efficiency = 1;
  const Population no_generation = Population::from_groups({battery_only, plain}).without_storage();
  EXPECT_TRUE(no_generation.physics.empty());
  EXPECT_TRUE(no_generation.physics_index.empty());
}

}  // namespace
}  // namespace smg
