#include "smg/demand_game/demand_profile.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <type_traits>
#include <vector>

namespace smg {
namespace {

TEST(DemandProfile, UsesTheNarrowestTypeThatHoldsEveryDemand) {
  EXPECT_EQ(DemandProfile::bytes_per_demand(0), 1u);
  EXPECT_EQ(DemandProfile::bytes_per_demand(255), 1u);
  EXPECT_EQ(DemandProfile::bytes_per_demand(256), 2u);
  EXPECT_EQ(DemandProfile::bytes_per_demand(65535), 2u);
  EXPECT_EQ(DemandProfile::bytes_per_demand(65536), 4u);
  EXPECT_EQ(DemandProfile(3, 5, 1000).bytes_per_demand(), 2u);
}

TEST(DemandProfile, KeepsEveryValueAtEveryWidth) {
  for (const std::int32_t top : {4, 255, 300, 65535, 70000, 2'000'000'000}) {
    std::vector<std::int32_t> values;
    for (int k = 0; k < 2 * 3; ++k) values.push_back(k == 4 ? top : k);
    const DemandProfile p = DemandProfile::from_values(values, 2, 3);
    EXPECT_EQ(p.stage_games(), 2u);
    EXPECT_EQ(p.users(), 3u);
    EXPECT_EQ(p.bytes_per_demand(), DemandProfile::bytes_per_demand(top));
    for (std::size_t s = 0; s < 2; ++s)
      for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(p(s, i), values[s * 3 + i]) << "top " << top;
    p.visit([&](const auto* d) {
      EXPECT_EQ(sizeof(*d), p.bytes_per_demand());
      EXPECT_EQ(static_cast<std::int32_t>(d[4]), top);
    });
    const DemandProfile copy = p;
    EXPECT_EQ(copy, p);
  }
}

TEST(DemandProfile, EqualityComparesDemandsNotStorage) {
  const std::vector<std::int32_t> values{0, 1, 2, 3};
  DemandProfile wide(2, 2, 70000);
  wide.visit([&](auto* d) {
    for (std::size_t k = 0; k < values.size(); ++k)
      d[k] = static_cast<std::remove_reference_t<decltype(*d)>>(values[k]);
  });
  EXPECT_EQ(wide, DemandProfile::from_values(values, 2, 2));
  EXPECT_FALSE(wide == DemandProfile::from_values(std::vector<std::int32_t>{0, 1, 2, 4}, 2, 2));
  EXPECT_FALSE(wide == DemandProfile::from_values(values, 1, 4));
  EXPECT_TRUE(DemandProfile().empty());
}

}  // namespace
}  // namespace smg
