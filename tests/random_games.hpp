#pragma once
// Seeded random demand-game instances for property tests.

#include <cstdint>
#include <numeric>
#include <queue>
#include <utility>
#include <vector>

#include "smg/model/population.hpp"
#include "smg/model/pricing_rule.hpp"
#include "smg/util/random.hpp"

namespace smg::testing {

/// Users without storage: θ_i with D_i = {dmin_i..dmax_i}.
inline Population make_population(std::vector<double> theta, std::vector<std::int32_t> dmin,
                                  std::vector<std::int32_t> dmax) {
  Population p;
  p.theta = std::move(theta);
  p.dmin = std::move(dmin);
  p.dmax = std::move(dmax);
  p.bmax.assign(p.theta.size(), 0);
  p.cmax = p.dmax;
  p.initial_storage.assign(p.theta.size(), 0);
  return p;
}

/// n users with θ ∈ [0.2, 3], dmin ∈ {0, 1, 2} (or 0), |D_i| ≤ max_levels.
inline Population random_population(Rng& rng, std::size_t n, int max_levels, bool positive_dmin = true) {
  Population p;
  for (std::size_t i = 0; i < n; ++i) {
    const auto lo = positive_dmin ? static_cast<std::int32_t>(rng.uniform_int(0, 2)) : 0;
    const auto hi = lo + static_cast<std::int32_t>(rng.uniform_int(0, max_levels - 1));
    p.theta.push_back(0.2 + 2.8 * rng.uniform01());
    p.dmin.push_back(lo);
    p.dmax.push_back(hi);
    p.bmax.push_back(0);
    p.cmax.push_back(hi);
    p.initial_storage.push_back(0);
  }
  return p;
}

/// Price coefficients with a ∈ [0.01, 1], b ∈ [0, 2].
inline StageCoefficients random_coefficients(Rng& rng) {
  return {0.01 + 0.99 * rng.uniform01(), 2.0 * rng.uniform01()};
}

/// Calls visit(profile) for every profile of D_1 × … × D_n.
template <class Visit>
void for_each_profile(const Population& p, Visit visit) {
  std::vector<std::int32_t> d(p.dmin.begin(), p.dmin.end());
  while (true) {
    visit(static_cast<const std::vector<std::int32_t>&>(d));
    std::size_t i = 0;
    while (i < d.size() && d[i] == p.dmax[i]) d[i] = p.dmin[i], ++i;
    if (i == d.size()) return;
    ++d[i];
  }
}

/// docs/model.md 3.7 by a heap instead of a threshold search: units ranked by value θ − a·q
/// (ties to the lower user index), unit m taken while its value exceeds L(m) = b + a·(D0 + m);
/// the same floating-point expressions as the potential maximiser, so the profiles must agree
/// exactly.
inline std::vector<std::int32_t> heap_greedy(const Population& p, StageCoefficients c) {
  std::vector<std::int32_t> d(p.dmin.begin(), p.dmin.end());
  const std::int64_t base = std::accumulate(d.begin(), d.end(), std::int64_t{0});
  auto next_value = [&](std::size_t i) { return p.theta[i] - c.a * static_cast<double>(d[i] + 1); };
  using Unit = std::pair<double, std::size_t>;
  auto after = [](const Unit& x, const Unit& y) {
    return x.first < y.first || (x.first == y.first && x.second > y.second);
  };
  std::priority_queue<Unit, std::vector<Unit>, decltype(after)> heap(after);
  for (std::size_t i = 0; i < p.size(); ++i)
    if (d[i] < p.dmax[i]) heap.push({next_value(i), i});
  for (std::int64_t m = 0; !heap.empty(); ++m) {
    const auto [value, i] = heap.top();
    if (!(value > c.b + c.a * static_cast<double>(base + m))) break;
    heap.pop();
    if (++d[i] < p.dmax[i]) heap.push({next_value(i), i});
  }
  return d;
}

}  // namespace smg::testing
