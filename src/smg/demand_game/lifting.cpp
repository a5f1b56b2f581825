#include "smg/demand_game/lifting.hpp"

#include "smg/model/error.hpp"

namespace smg {

bool has_storage(const Population& users) {
  for (std::int32_t b : users.bmax)
    if (b > 0) return true;
  return false;
}

void require_demand_game(const Population& users) {
  users.require_linear_utility("the demand game G2");
  if (has_storage(users)) require_liftable(users);
}

void require_liftable(const Population& users) {
  users.require_linear_utility("lifting the demand-game equilibrium (docs/model.md 3.5)");
  for (std::size_t i = 0; i < users.size(); ++i)
    if (users.cmax[i] < users.dmax[i] + users.bmax[i])
      throw Error("users",
                  fmt::format("user {} has cmax = {} < dmax + bmax = {} + {}; the demand-game equilibrium can be "
                              "lifted to the storage game only if every user can consume d + b (cmax ≥ dmax + bmax)",
                              i + 1, users.cmax[i], users.dmax[i], users.bmax[i]));
}

}  // namespace smg
