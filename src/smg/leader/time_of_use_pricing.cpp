#include "smg/leader/time_of_use_pricing.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <numeric>
#include <utility>

#include <fmt/format.h>

#include "smg/leader/leader_payoff.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

/// A whole number 1..stages at text[from, to), or throws naming the block.
int stage_number(const std::string& text, const std::string& part, int stages, const std::string& key) {
  const std::string trimmed = [&] {
    const auto a = text.find_first_not_of(" \t"), b = text.find_last_not_of(" \t");
    return a == std::string::npos ? std::string() : text.substr(a, b - a + 1);
  }();
  const bool digits =
      !trimmed.empty() && trimmed.size() <= 9 && std::all_of(trimmed.begin(), trimmed.end(), [](char c) {
        return c >= '0' && c <= '9';
      });
  if (!digits)
    throw SettingsError(key, fmt::format("block \"{}\" is not FIRST-LAST with whole stage numbers (e.g. 1-7); give "
                                         "blocks like \"1-7,8-17,18-24\"",
                                         part));
  const int v = std::atoi(trimmed.c_str());
  if (v < 1 || v > stages)
    throw SettingsError(key, fmt::format("block \"{}\": stage {} is outside the scenario's stages 1..{}", part, v,
                                         stages));
  return v;
}

/// The leader's expected payoff over a block's stage games at price p and total demand D (the
/// same at each of them): Σ_s Pr_s·[p·D − C·(D − e_s) − ½k·(D − e_s − r0)²] from its moments.
struct BlockMoments {
  double weight = 0;     ///< W = Σ Pr_s
  double energy = 0;     ///< Σ Pr_s·e_s
  double shifted = 0;    ///< Σ Pr_s·(e_s + r0)
  double shifted2 = 0;   ///< Σ Pr_s·(e_s + r0)²

  double payoff(const LeaderCosts& c, double p, double D) const {
    return weight * (p - c.unit_cost) * D + c.unit_cost * energy -
           0.5 * c.penalty * (weight * D * D - 2 * D * shifted + shifted2);
  }
};

}  // namespace

std::vector<TariffBlock> parse_tariff_blocks(const std::string& text, int stages, const std::string& key) {
  std::vector<TariffBlock> blocks;
  std::size_t from = 0;
  while (true) {
    const std::size_t comma = text.find(',', from);
    const std::string part = text.substr(from, comma == std::string::npos ? std::string::npos : comma - from);
    const std::size_t dash = part.find('-');
    TariffBlock b;
    b.first_stage = stage_number(part.substr(0, dash), part, stages, key);
    b.last_stage = dash == std::string::npos ? b.first_stage : stage_number(part.substr(dash + 1), part, stages, key);
    if (b.last_stage < b.first_stage)
      throw SettingsError(key, fmt::format("block \"{}\" ends before it starts; give FIRST-LAST with FIRST <= LAST",
                                           part));
    const int expected = blocks.empty() ? 1 : blocks.back().last_stage + 1;
    if (b.first_stage < expected)
      throw SettingsError(key, fmt::format("block \"{}\" overlaps the block before it (which ends at stage {}); blocks "
                                           "go in stage order, each starting after the last",
                                           part, expected - 1));
    if (b.first_stage > expected)
      throw SettingsError(key, fmt::format("block \"{}\" leaves stage{} {} in no block; blocks must cover every stage "
                                           "1..{} once",
                                           part, b.first_stage - expected > 1 ? "s" : "",
                                           b.first_stage - expected > 1
                                               ? fmt::format("{}-{}", expected, b.first_stage - 1)
                                               : std::to_string(expected),
                                           stages));
    blocks.push_back(b);
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  if (blocks.back().last_stage != stages)
    throw SettingsError(key, fmt::format("\"{}\" leaves stages {}-{} in no block; blocks must cover every stage 1..{} "
                                         "once",
                                         text, blocks.back().last_stage + 1, stages, stages));
  return blocks;
}

std::string tariff_blocks_text(const std::vector<TariffBlock>& blocks) {
  std::string out;
  for (const TariffBlock& b : blocks) {
    if (!out.empty()) out += ",";
    out += b.first_stage == b.last_stage ? std::to_string(b.first_stage)
                                         : fmt::format("{}-{}", b.first_stage, b.last_stage);
  }
  return out;
}

std::vector<TariffBlock> default_tariff_blocks(int stages) {
  SMG_CHECK(stages >= 1, "a horizon has a stage");
  const int B = std::min(stages, 3);
  std::vector<TariffBlock> blocks;
  for (int k = 0; k < B; ++k) blocks.push_back({k * stages / B + 1, (k + 1) * stages / B, 0.0});
  return blocks;
}

TimeOfUsePricingResult search_time_of_use_pricing(const Scenario& scenario, const std::vector<TariffBlock>& blocks,
                                                  const DemandGameOptions& lower, const std::string& key) {
  const auto start = std::chrono::steady_clock::now();
  if (!scenario.leader)
    throw Error(fmt::format("{}{}the best time-of-use tariff maximises the leader's payoff U, which needs [leader] "
                            "costs; add a [leader] table",
                            scenario.source, scenario.source.empty() ? "" : ": "));
  const Population& users = scenario.users;
  users.require_linear_utility("the best time-of-use tariff");
  const RenewableChain& chain = scenario.chain;
  const int T = chain.stages(), L = chain.levels();
  // The blocks must cover 1..T in order (checked as parse_tariff_blocks does).
  (void)parse_tariff_blocks(tariff_blocks_text(blocks), T, key);

  // The demand curve: distinct θ descending, D on [θ_(k+1), θ_(k)) = Σ dmin + Σ_{θ ≥ θ_(k)} (dmax − dmin).
  std::vector<std::pair<double, double>> units(users.size());  // (θ_i, dmax_i − dmin_i)
  double base = 0;
  for (std::size_t i = 0; i < users.size(); ++i) {
    units[i] = {users.theta[i], static_cast<double>(users.dmax[i] - users.dmin[i])};
    base += users.dmin[i];
  }
  std::sort(units.begin(), units.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  std::vector<double> value, below;  // θ_(k) and D on the interval just below it
  {
    double D = base;
    for (std::size_t i = 0; i < units.size();) {
      const double v = units[i].first;
      for (; i < units.size() && units[i].first == v; ++i) D += units[i].second;
      if (!(v > 0)) break;  // the box starts at 0
      value.push_back(v);
      below.push_back(D);
    }
  }
  TimeOfUsePricingResult r;
  r.price_high = value.empty() ? 0 : value.front();

  const std::vector<double> reach = chain.reach_probabilities();
  const LeaderCosts& costs = *scenario.leader;
  struct Best {
    std::size_t k;  // value.size(): the top point p = θ_(1) with D = base
    double sup;
  };
  std::vector<Best> best;
  for (const TariffBlock& b : blocks) {
    BlockMoments m;
    for (int t = b.first_stage - 1; t < b.last_stage; ++t)
      for (int l = 0; l < L; ++l) {
        const double pr = reach[static_cast<std::size_t>(t * L + l)], e = chain.energy(t, l);
        m.weight += pr;
        m.energy += pr * e;
        m.shifted += pr * (e + costs.target);
        m.shifted2 += pr * (e + costs.target) * (e + costs.target);
      }
    Best top{value.size(), m.payoff(costs, r.price_high, base)};
    for (std::size_t k = 0; k < value.size(); ++k)
      if (const double u = m.payoff(costs, value[k], below[k]); u > top.sup) top = {k, u};
    best.push_back(top);
    TimeOfUseBlockOptimum o;
    o.block = b;
    o.supremum = top.sup;
    o.breakpoints = static_cast<std::int64_t>(value.size()) + 1;
    r.blocks.push_back(o);
    r.supremum += top.sup;
  }

  // The points: the top point, or just below θ_(k), by at most half the interval and so little
  // that U_b loses at most 1e-9·max(1, |sup U|)/B; attained where the block's demand is 0 (U_b
  // constant on the interval: its lower end).
  const double allowed = 1e-9 * std::max(1.0, std::abs(r.supremum)) / static_cast<double>(blocks.size());
  r.best = PricingRule{};
  r.best.family = PriceRuleFamily::TimeOfUse;
  r.attained = true;
  for (std::size_t j = 0; j < blocks.size(); ++j) {
    TimeOfUseBlockOptimum& o = r.blocks[j];
    const std::size_t k = best[j].k;
    if (k == value.size()) {
      o.block.price = r.price_high;
      o.total_demand = base;
      o.attained = true;
    } else {
      const double low = k + 1 < value.size() ? value[k + 1] : 0.0;
      o.total_demand = below[k];
      const double W = static_cast<double>(o.block.last_stage - o.block.first_stage + 1);
      if (!(below[k] > 0)) {
        o.block.price = low;
        o.attained = true;
      } else {
        const double step = std::min(0.5 * (value[k] - low), 0.5 * allowed / (W * below[k]));
        double p = value[k] - step;
        if (!(p < value[k])) p = std::nextafter(value[k], 0.0);
        o.block.price = std::max(p, low);
        o.attained = false;
      }
    }
    o.breakpoint = o.attained ? o.block.price : value[k];
    r.attained = r.attained && o.attained;
    r.best.blocks.push_back(o.block);
  }

  DemandGameOptions with_profiles = lower;
  with_profiles.profiles = true;
  r.best_solution = DemandGameSolver(scenario).solve(r.best, with_profiles);
  r.leader_payoff = expected_leader_payoff(costs, r.best_solution.outcomes);
  // Each block's U_b at its point, from the solution (its stage games only).
  for (TimeOfUseBlockOptimum& o : r.blocks) {
    o.leader_payoff = 0;
    for (const StageOutcome& s : r.best_solution.outcomes)
      if (s.t + 1 >= o.block.first_stage && s.t + 1 <= o.block.last_stage)
        o.leader_payoff += s.probability * stage_leader_payoff(costs, s.price, s.total_demand, s.e);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace smg
