#include "smg/model/pricing_rule.hpp"

#include <cmath>

#include "smg/util/error.hpp"

namespace smg {

void PricingRule::validate() const {
  const std::pair<const char*, double> parameters[] = {
      {"pricing.alpha", alpha}, {"pricing.beta", beta}, {"pricing.gamma1", gamma1}, {"pricing.gamma2", gamma2}};
  for (const auto& [key, value] : parameters)
    if (!std::isfinite(value) || value <= 0)
      throw Error(key, fmt::format("value {} is not allowed, must be a finite number > 0", value));
}

}  // namespace smg
