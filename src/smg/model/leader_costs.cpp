#include "smg/model/leader_costs.hpp"

#include <cmath>

#include "smg/util/error.hpp"

namespace smg {

void LeaderCosts::validate() const {
  if (!std::isfinite(unit_cost) || unit_cost <= 0)
    throw Error("leader.unit_cost", fmt::format("value {} is not allowed, must be a finite number > 0", unit_cost));
  if (!std::isfinite(penalty) || penalty <= 0)
    throw Error("leader.penalty", fmt::format("value {} is not allowed, must be a finite number > 0", penalty));
  if (!std::isfinite(target))
    throw Error("leader.target", fmt::format("value {} is not allowed, must be a finite number", target));
}

}  // namespace smg
