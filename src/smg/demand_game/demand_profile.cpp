#include "smg/demand_game/demand_profile.hpp"

#include <algorithm>
#include <limits>

#include "smg/util/error.hpp"

namespace smg {

std::size_t DemandProfile::bytes_per_demand(std::int32_t max_demand) {
  if (max_demand <= std::numeric_limits<std::uint8_t>::max()) return 1;
  if (max_demand <= std::numeric_limits<std::uint16_t>::max()) return 2;
  return 4;
}

DemandProfile::DemandProfile(std::size_t stage_games, std::size_t users, std::int32_t max_demand)
    : stage_games_(stage_games), users_(users), width_(static_cast<std::uint8_t>(bytes_per_demand(max_demand))) {
  SMG_CHECK(max_demand >= 0, "max demand {} < 0", max_demand);
  bytes_ = LargeBuffer<std::uint8_t>(stage_games * users * width_);
}

DemandProfile DemandProfile::from_values(std::span<const std::int32_t> demands, std::size_t stage_games,
                                         std::size_t users) {
  SMG_CHECK(demands.size() == stage_games * users, "{} demands for {} stage games of {} users", demands.size(),
            stage_games, users);
  const auto [lo, hi] = std::minmax_element(demands.begin(), demands.end());
  SMG_CHECK(demands.empty() || *lo >= 0, "negative demand {}", *lo);
  DemandProfile profile(stage_games, users, demands.empty() ? 0 : *hi);
  profile.visit([&](auto* p) {
    using T = std::remove_pointer_t<decltype(p)>;
    std::transform(demands.begin(), demands.end(), p, [](std::int32_t d) { return static_cast<T>(d); });
  });
  return profile;
}

bool DemandProfile::operator==(const DemandProfile& other) const {
  if (stage_games_ != other.stage_games_ || users_ != other.users_) return false;
  for (std::size_t s = 0; s < stage_games_; ++s)
    for (std::size_t i = 0; i < users_; ++i)
      if ((*this)(s, i) != other(s, i)) return false;
  return true;
}

}  // namespace smg
