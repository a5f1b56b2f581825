#include "smg/demand_game/stage_game.hpp"
#include "smg/util/parallel.hpp"

#include <algorithm>

namespace smg {

std::int64_t StageGame::total(std::span<const std::int32_t> d) {
  std::int64_t sum = 0;
#pragma omp parallel for reduction(+ : sum) schedule(static) if (d.size() >= kParallelThreshold)
  for (std::size_t i = 0; i < d.size(); ++i) sum += d[i];
  return sum;
}

double StageGame::potential(std::span<const std::int32_t> d) const {
  double linear = 0, squares = 0;
  const auto D = static_cast<double>(total(d));
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double x = d[i];
    linear += (users_.theta[i] - b_) * x;
    squares += x * x;
  }
  return linear - 0.5 * a_ * (squares + D * D);
}

double StageGame::ne_gap(std::span<const std::int32_t> d) const {
  const auto D = static_cast<double>(total(d));
  double gap = 0;
#pragma omp parallel for reduction(max : gap) schedule(static) if (d.size() >= kParallelThreshold)
  for (std::size_t i = 0; i < d.size(); ++i) gap = std::max(gap, best_response_gain(i, d[i], D));
  return gap;
}

}  // namespace smg
