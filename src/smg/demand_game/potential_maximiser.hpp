#pragma once
// Exact potential maximiser of a G2 stage game (SPEC 3.7), the default equilibrium
// selection. Raising user i from d_i to d_i + 1 changes φ by v − b − a·D, where
// v = θ_i − a·(d_i + 1) is the unit's value and D the current total. Greedy from d = dmin,
// always taking the unit of largest value (ties: lower user index) while the change is
// > 0, reaches a global maximiser of φ, hence a pure Nash equilibrium.
//
// With units ranked by value v_0 ≥ v_1 ≥ …, unit m is taken iff v_m > L(m) := b + a·(D0 + m)
// (D0 = Σ dmin), a prefix. Its length is M = min{ m : N(L(m)) ≤ m }, N(x) = #units with
// value > x. Users are sorted by θ once, in classes of equal (dmin, dmax); N(x) is then
// a binary search per class and demand level, so the totals cost O(dmax·log n·log U) per
// stage game and a profile O(n) more.

#include <cstdint>
#include <span>
#include <vector>

#include "smg/model/population.hpp"
#include "smg/model/pricing_rule.hpp"

namespace smg {

class PotentialMaximiser {
 public:
  explicit PotentialMaximiser(const Population& users);

  /// Total demand D* = D0 + M at the greedy maximiser of φ for price P = a·D + b.
  std::int64_t total(StageCoefficients c) const;
  /// Writes the maximiser d* (one entry per user) to `demands`; returns its total.
  std::int64_t profile(StageCoefficients c, std::span<std::int32_t> demands) const;

  /// Units with value θ − a·(k+1) > x over all users and levels (N(x) above).
  std::int64_t units_above(double a, double x) const;

 private:
  struct DemandClass {
    std::int32_t dmin, dmax;
    std::vector<double> theta_descending;
  };
  std::int64_t taken_units(StageCoefficients c) const;         // M
  double marginal_unit_value(double a, std::int64_t m) const;  // v_{m−1}, the m-th largest

  const Population& users_;
  std::vector<DemandClass> classes_;
  std::int64_t base_total_ = 0;  // D0 = Σ dmin
  std::int64_t unit_count_ = 0;  // U = Σ (dmax − dmin)
};

}  // namespace smg
