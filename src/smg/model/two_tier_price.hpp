#pragma once
// A price nonlinear in total demand D, the counterexample of docs/model.md "Price rules and the
// potential": a two-tier slope, P(D) = b + a·D up to the threshold D*, b + a·D* + a_high·(D − D*)
// above it. With a_high ≠ a its stage games are not exact potential games (the 4-cycle below),
// so the potential maximiser refuses it; it is the stage price of [pricing] rule = "two-tier"
// (PricingRule::stage_price), solved by best-response dynamics (demand_game/best_response_dynamics.hpp).

#include <cstdint>

namespace smg {

struct TwoTierPrice {
  double a = 0;          ///< slope up to the threshold, money per unit² of energy
  double b = 0;          ///< intercept, money per unit of energy
  double threshold = 0;  ///< D*, units of energy
  double a_high = 0;     ///< slope above D*

  double price(double total) const {
    return total <= threshold ? b + a * total : b + a * threshold + a_high * (total - threshold);
  }
  /// User i's stage payoff g_i = θ_i·d_i − P(D)·d_i (docs/model.md 3.2).
  double payoff(double theta, std::int64_t own, double total) const {
    return (theta - price(total)) * static_cast<double>(own);
  }
};

/// Monderer–Shapley's 4-cycle of a 2-user game with payoff(user, d1, d2): user 1 moves x1 → y1,
/// user 2 x2 → y2, user 1 back, user 2 back; the sum of the movers' payoff changes. An exact
/// potential exists only if every such sum is 0.
template <class Payoff>
double four_cycle_sum(Payoff payoff, std::int64_t x1, std::int64_t x2, std::int64_t y1, std::int64_t y2) {
  return (payoff(0, y1, x2) - payoff(0, x1, x2)) + (payoff(1, y1, y2) - payoff(1, y1, x2)) +
         (payoff(0, x1, y2) - payoff(0, y1, y2)) + (payoff(1, x1, x2) - payoff(1, x1, y2));
}

}  // namespace smg
