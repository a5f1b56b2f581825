#pragma once
// One stage game of the demand game G2 at a renewable energy e (docs/model.md 3.2–3.6), with
// price P = a·D + b for total demand D:
//   payoff   g_i(d) = θ_i·d_i − (a·D + b)·d_i
//   potential φ(d)  = Σ_i (θ_i − b)·d_i − ½·a·(Σ_i d_i² + D²)
//   best response to D_−i: maximise f(x) = (θ_i − b − a·D_−i)·x − a·x² over x ∈ D_i,
//   x* = (θ_i − b − a·D_−i)/(2a), best integer ⌊x*⌋ or ⌈x*⌉ clipped to D_i.

#include <cmath>
#include <cstdint>
#include <limits>
#include <span>

#include "smg/model/population.hpp"
#include "smg/model/pricing_rule.hpp"

namespace smg {

class StageGame {
 public:
  StageGame(const Population& users, StageCoefficients c) : users_(users), a_(c.a), b_(c.b) {}

  double a() const { return a_; }
  double b() const { return b_; }

  /// f(x) = (θ − b − a·D_−i)·x − a·x²: user i's payoff at x against others' total D_−i.
  double response_payoff(std::size_t i, double others_total, std::int64_t x) const {
    const double xd = static_cast<double>(x);
    return (users_.theta[i] - b_ - a_ * others_total) * xd - a_ * xd * xd;
  }
  /// g_i at profile total D with own demand d_i.
  double payoff(std::size_t i, std::int64_t d_i, double total) const {
    return response_payoff(i, total - static_cast<double>(d_i), d_i);
  }

  /// Exact best response (docs/model.md 3.6); of two equally good integers the smaller is taken.
  std::int32_t best_response(std::size_t i, double others_total) const {
    const double x_star = (users_.theta[i] - b_ - a_ * others_total) / (2 * a_);
    const std::int32_t lo = users_.dmin[i], hi = users_.dmax[i];
    if (!(x_star > lo)) return lo;  // also catches NaN
    if (x_star >= hi) return hi;
    const auto down = static_cast<std::int32_t>(std::floor(x_star));
    const std::int32_t up = down + 1;  // ≤ hi since x* < hi
    return response_payoff(i, others_total, up) > response_payoff(i, others_total, down) ? up : down;
  }

  /// Unilateral gain of user i: max_x f(x) − f(d_i) ≥ 0.
  double best_response_gain(std::size_t i, std::int32_t d_i, double total) const {
    const double others = total - d_i;
    // f is concave, so d_i is a best response iff neither neighbour is better:
    // f(d+1) − f(d) = c − a(2d + 1), f(d−1) − f(d) = a(2d − 1) − c, c = θ − b − a·D_−i.
    // A neighbour counts as better only by more than the rounding of these few operations
    // (8 ulps of their largest term): a tie in exact arithmetic (θ_i − b − a(D_−i + d_i) = a·d_i,
    // the potential maximiser's threshold) is not a gain because rounding tips it.
    const double c = users_.theta[i] - b_ - a_ * others;
    const double rounding =
        8 * std::numeric_limits<double>::epsilon() *
        (std::abs(users_.theta[i]) + std::abs(b_) + a_ * (std::abs(others) + 2.0 * std::abs(d_i) + 1));
    const bool up = d_i < users_.dmax[i] && c - a_ * (2.0 * d_i + 1) > rounding;
    const bool down = d_i > users_.dmin[i] && a_ * (2.0 * d_i - 1) - c > rounding;
    if (!up && !down) return 0.0;
    return response_payoff(i, others, best_response(i, others)) - response_payoff(i, others, d_i);
  }

  /// φ(d) of a whole profile.
  double potential(std::span<const std::int32_t> d) const;
  /// Σ_i d_i.
  static std::int64_t total(std::span<const std::int32_t> d);
  /// NE gap certificate (docs/model.md 4.4): the largest unilateral gain over all users.
  double ne_gap(std::span<const std::int32_t> d) const;

 private:
  const Population& users_;
  double a_;
  double b_;
};

}  // namespace smg
