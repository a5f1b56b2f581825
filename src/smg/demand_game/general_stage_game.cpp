#include "smg/demand_game/general_stage_game.hpp"

#include <algorithm>

namespace smg {

std::int32_t GeneralStageGame::best_response(std::size_t i, double others_total) const {
  std::int32_t best = users_.dmin[i];
  double best_value = response_payoff(i, others_total, best);
  for (std::int32_t x = best + 1; x <= users_.dmax[i]; ++x) {
    const double v = response_payoff(i, others_total, x);
    if (v > best_value) best = x, best_value = v;
  }
  return best;
}

double GeneralStageGame::best_response_gain(std::size_t i, std::int32_t d_i, double total) const {
  const double others = total - d_i;
  const double current = response_payoff(i, others, d_i);
  return std::max(0.0, response_payoff(i, others, best_response(i, others)) - current);
}

double GeneralStageGame::ne_gap(std::span<const std::int32_t> d) const {
  std::int64_t total = 0;
  for (std::int32_t x : d) total += x;
  double gap = 0;
  for (std::size_t i = 0; i < d.size(); ++i)
    gap = std::max(gap, best_response_gain(i, d[i], static_cast<double>(total)));
  return gap;
}

}  // namespace smg
