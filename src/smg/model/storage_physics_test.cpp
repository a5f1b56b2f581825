#include "smg/model/storage_physics.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "smg/util/random.hpp"

namespace smg {
namespace {

TEST(StoragePhysics, DefaultsAreIdealStorage) {
  const StoragePhysics ideal;
  EXPECT_TRUE(ideal.is_default());
  for (std::int32_t b = 0; b <= 3; ++b)
    for (std::int32_t d = 0; d <= 3; ++d)
      for (std::int32_t c = 0; c <= 7; ++c) {
        const std::optional<StorageStep> s = ideal.step(b, 3, d, c, 0);
        const bool feasible = b + d - 3 <= c && c <= b + d;  // docs/model.md 2.4
        ASSERT_EQ(s.has_value(), feasible) << b << " " << d << " " << c;
        if (!s) continue;
        EXPECT_EQ(s->next, b + d - c);  // exactly, as a double
        EXPECT_EQ(s->cost, 0);
        EXPECT_EQ(s->lost, 0);
        const StorageTransition to = StoragePhysics::round(s->next, 3);
        EXPECT_EQ(to.low, b + d - c);
        EXPECT_EQ(to.p_high, 0);
      }
}

TEST(StoragePhysics, CanStoreOnlyWithRoomAndFlowsBothWays) {
  StoragePhysics p;
  EXPECT_TRUE(p.can_store(1, 0));
  EXPECT_FALSE(p.can_store(0, 0));  // no room
  p.generation_share = 0.5;
  EXPECT_FALSE(p.can_store(0, 0));  // own generation alone stores nothing
  EXPECT_TRUE(p.can_store(2, 0));
  p.charge_limit = 0;
  EXPECT_FALSE(p.can_store(2, 0));  // never takes energy in
  EXPECT_TRUE(p.can_store(2, 1));   // but may deliver what it starts with
  p.charge_limit = 1;
  p.discharge_limit = 0;
  EXPECT_FALSE(p.can_store(2, 1));  // never delivers
}

TEST(StoragePhysics, StepFollowsTheDocumentedFormulas) {
  StoragePhysics p;
  p.charge_efficiency = 0.9;
  p.discharge_efficiency = 0.8;
  p.standing_loss = 0.1;
  p.charge_limit = 2;
  p.discharge_limit = 1.5;
  p.throughput_cost = 0.05;
  p.holding_cost = 0.01;
  // b = 2, buy 3, consume 1, no generation: f = 2 ≤ x̄, room (4 − 1.8)/0.9 ≥ 2: all stored.
  std::optional<StorageStep> s = p.step(2, 4, 3, 1, 0);
  ASSERT_TRUE(s);
  EXPECT_DOUBLE_EQ(s->charge, 2);
  EXPECT_DOUBLE_EQ(s->next, 0.9 * 2 + 0.9 * 2);
  EXPECT_DOUBLE_EQ(s->lost, 0.1 * 2 + 0.2);
  EXPECT_DOUBLE_EQ(s->cost, 0.05 * 2 + 0.01 * 2);
  // f = 3 > x̄ = 2 without own generation: the extra bought unit has nowhere to go.
  EXPECT_FALSE(p.step(2, 4, 3, 0, 0));
  // Buying 2 with own generation 1.5: the 1.5 that does not fit is curtailed generation.
  s = p.step(2, 4, 2, 0, 1.5);
  ASSERT_TRUE(s);
  EXPECT_DOUBLE_EQ(s->charge, 2);
  EXPECT_DOUBLE_EQ(s->curtailed, 1.5);
  EXPECT_FALSE(p.step(2, 4, 3, 0, 0.5));  // curtailing 1.5 > g = 0.5 would waste bought energy
  // Discharge 1 from b = 2: needs 1/0.8 = 1.25 ≤ 0.9·2; β' = 1.8 − 1.25.
  s = p.step(2, 4, 0, 1, 0);
  ASSERT_TRUE(s);
  EXPECT_DOUBLE_EQ(s->discharge, 1);
  EXPECT_DOUBLE_EQ(s->next, 1.8 - 1.25);
  EXPECT_FALSE(p.step(2, 4, 0, 2, 0));  // 2 > ȳ = 1.5
  EXPECT_FALSE(p.step(1, 4, 0, 1, 0));  // 1.25 > 0.9 stored
  // Full battery: charging stops at bmax, the rest of the generation is curtailed.
  s = p.step(4, 4, 0, 0, 3);
  ASSERT_TRUE(s);
  EXPECT_DOUBLE_EQ(s->charge, (4 - 3.6) / 0.9);
  EXPECT_DOUBLE_EQ(s->next, 4);
  EXPECT_DOUBLE_EQ(s->curtailed, 3 - (4 - 3.6) / 0.9);
}

TEST(StoragePhysics, EnergyIsConservedAndDminDminIsAlwaysFeasible) {
  Rng rng(11);
  for (int trial = 0; trial < 2000; ++trial) {
    StoragePhysics p;
    p.charge_efficiency = 0.5 + 0.5 * rng.uniform01();
    p.discharge_efficiency = 0.5 + 0.5 * rng.uniform01();
    p.standing_loss = 0.3 * rng.uniform01();
    p.charge_limit = rng.uniform01() < 0.3 ? StoragePhysics::kNoLimit : 3 * rng.uniform01();
    p.discharge_limit = rng.uniform01() < 0.3 ? StoragePhysics::kNoLimit : 3 * rng.uniform01();
    const std::int32_t bmax = static_cast<std::int32_t>(rng.uniform_int(1, 5));
    const std::int32_t b = static_cast<std::int32_t>(rng.uniform_int(0, bmax));
    const double g = rng.uniform01() < 0.5 ? 0 : 4 * rng.uniform01();
    const std::int32_t dmin = static_cast<std::int32_t>(rng.uniform_int(0, 3));
    ASSERT_TRUE(p.step(b, bmax, dmin, dmin, g)) << trial;
    for (std::int32_t d = 0; d <= 4; ++d)
      for (std::int32_t c = 0; c <= 8; ++c) {
        const std::optional<StorageStep> s = p.step(b, bmax, d, c, g);
        if (!s) continue;
        EXPECT_NEAR(b + s->charge - s->discharge, s->next + s->lost, 1e-9);
        EXPECT_NEAR(d + g, c + s->charge - s->discharge + s->curtailed, 1e-9);  // balance at the meter
        EXPECT_LE(s->curtailed, g + 1e-12);
        EXPECT_GE(s->next, 0);
        EXPECT_LE(s->next, bmax);
        EXPECT_LE(s->charge, p.charge_limit + 1e-9);
        EXPECT_LE(s->discharge, p.discharge_limit + 1e-9);
        EXPECT_TRUE(s->charge == 0 || s->discharge == 0);
        const StorageTransition to = StoragePhysics::round(s->next, bmax);
        EXPECT_NEAR(to.low + to.p_high, s->next, 1e-9);  // lottery rounding is exact in expectation
        EXPECT_GE(to.p_high, 0);
        EXPECT_LT(to.p_high, 1);
        EXPECT_LE(to.low + (to.p_high > 0 ? 1 : 0), bmax);
      }
  }
}

}  // namespace
}  // namespace smg
