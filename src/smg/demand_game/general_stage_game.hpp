#pragma once
// One stage game of G2 under a price that need not be affine in total demand D (docs/model.md
// 3.3a): user i's payoff g_i(d) = θ_i·d_i − P(D)·d_i with the stage's TwoTierPrice P (an affine
// price is the special case D* = +∞). Without an exact potential there is no closed form and no
// greedy: a best response is an exact scan of D_i against the others' fixed total, O(dmax − dmin)
// per user, and the NE gap is the largest gain such a scan finds.

#include <cstdint>
#include <span>

#include "smg/model/population.hpp"
#include "smg/model/two_tier_price.hpp"

namespace smg {

class GeneralStageGame {
 public:
  GeneralStageGame(const Population& users, TwoTierPrice price) : users_(users), price_(price) {}

  const TwoTierPrice& price() const { return price_; }

  /// User i's payoff with own demand x against the others' total D_−i: (θ_i − P(D_−i + x))·x.
  double response_payoff(std::size_t i, double others_total, std::int64_t x) const {
    return price_.payoff(users_.theta[i], x, others_total + static_cast<double>(x));
  }
  /// Exact best response by a scan of D_i; of equally good demands the smallest is taken.
  std::int32_t best_response(std::size_t i, double others_total) const;
  /// Unilateral gain of user i at own demand d_i in a profile of total `total`: max_x f(x) − f(d_i) ≥ 0.
  double best_response_gain(std::size_t i, std::int32_t d_i, double total) const;
  /// NE gap certificate (docs/model.md 4.4) of a whole profile: the largest unilateral gain.
  double ne_gap(std::span<const std::int32_t> d) const;

 private:
  const Population& users_;
  TwoTierPrice price_;
};

}  // namespace smg
