#include "smg/demand_game/stage_game.hpp"
#include "smg/util/parallel_for.hpp"

#include <algorithm>
#include <functional>

namespace smg {

std::int64_t StageGame::total(std::span<const std::int32_t> d) {
  return parallel_reduce(
      0, static_cast<std::int64_t>(d.size()), d.size() >= kParallelThreshold, std::int64_t{0},
      [&](std::int64_t i) { return std::int64_t{d[static_cast<std::size_t>(i)]}; }, std::plus<>());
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
  return parallel_reduce(
      0, static_cast<std::int64_t>(d.size()), d.size() >= kParallelThreshold, 0.0,
      [&](std::int64_t i) {
        const auto u = static_cast<std::size_t>(i);
        return best_response_gain(u, d[u], D);
      },
      [](double a, double b) { return std::max(a, b); });
}

}  // namespace smg
