#include "smg/leader/cce_band.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <coin/ClpSimplex.hpp>

#include <fmt/format.h>

#include "smg/model/leader_costs.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

// The payoff of every user at every joint action (joint-major) and U at every joint action.
struct StageTable {
  std::size_t users = 0, joints = 0;
  std::vector<int> count;           // A_u
  std::vector<std::size_t> stride;  // Π_{v>u} A_v
  std::vector<std::size_t> class_of;
  std::vector<double> payoff;  // joints × users
  std::vector<double> leader;  // joints
};

StageTable stage_table(const StorageGame& game, int t, int l, std::size_t max_joint_actions) {
  if (!game.leader()) throw SettingsError("leader", "is missing; the CCE band is a band of the leader's payoff");
  StageTable s;
  const std::vector<std::uint32_t> of = game.user_classes();
  s.users = of.size();
  for (std::size_t u = 0; u < s.users; ++u) {
    if (game.bmax(of[u]) != 0)
      throw SettingsError("users",
                          fmt::format("user {} has a battery; the CCE band is of a stage game without storage", u + 1));
    s.class_of.push_back(of[u]);
    s.count.push_back(game.action_count(of[u], t, l, 0));
  }
  s.joints = 1;
  s.stride.assign(s.users, 1);
  for (std::size_t u = s.users; u-- > 0;) {
    s.stride[u] = s.joints;
    if (s.joints > max_joint_actions / static_cast<std::size_t>(s.count[u]))
      throw SettingsError("users", fmt::format("the stage game has more than {} joint actions; the CCE band "
                                               "enumerates them",
                                               max_joint_actions));
    s.joints *= static_cast<std::size_t>(s.count[u]);
  }
  const double slope = game.slope(t, l), intercept = game.intercept(t, l), e = game.energy(t, l);
  s.payoff.resize(s.joints * s.users);
  s.leader.resize(s.joints);
  for (std::size_t j = 0; j < s.joints; ++j) {
    double D = 0;
    for (std::size_t u = 0; u < s.users; ++u)
      D += game.action(s.class_of[u], t, l, 0, static_cast<int>(j / s.stride[u] % s.count[u])).demand;
    const double price = slope * D + intercept;
    for (std::size_t u = 0; u < s.users; ++u) {
      const int k = static_cast<int>(j / s.stride[u] % s.count[u]);
      const StorageAction a = game.action(s.class_of[u], t, l, 0, k);
      s.payoff[j * s.users + u] =
          game.utility(s.class_of[u], a.consumption) - game.action_cost(s.class_of[u], t, l, 0, k) - price * a.demand;
    }
    s.leader[j] = stage_leader_payoff(*game.leader(), price, D, e);
  }
  return s;
}

// max (direction −1) or min (1) of Σ μ·U over the CCE polytope; writes μ.
double solve(const StageTable& s, double direction, std::vector<double>& mu) {
  // Rows: per user u and deviation k, Σ_a μ(a)·[u_u(a) − u_u(k, a_−u)] ≥ 0; then Σ μ = 1.
  std::size_t rows = 1;
  for (int c : s.count) rows += static_cast<std::size_t>(c);
  std::vector<CoinBigIndex> start{0};
  std::vector<int> index;
  std::vector<double> value;
  for (std::size_t j = 0; j < s.joints; ++j) {
    int row = 0;
    for (std::size_t u = 0; u < s.users; ++u) {
      const std::size_t own = j / s.stride[u] % static_cast<std::size_t>(s.count[u]);
      for (int k = 0; k < s.count[u]; ++k, ++row) {
        const std::size_t deviated = j - own * s.stride[u] + static_cast<std::size_t>(k) * s.stride[u];
        const double gain = s.payoff[j * s.users + u] - s.payoff[deviated * s.users + u];
        if (gain != 0) index.push_back(row), value.push_back(gain);
      }
    }
    index.push_back(row), value.push_back(1.0);  // Σ μ = 1
    start.push_back(static_cast<CoinBigIndex>(index.size()));
  }
  std::vector<double> column_low(s.joints, 0.0), column_high(s.joints, 1.0), row_low(rows, 0.0),
      row_high(rows, COIN_DBL_MAX);
  row_low[rows - 1] = row_high[rows - 1] = 1;
  ClpSimplex model;
  model.setLogLevel(0);
  model.loadProblem(static_cast<int>(s.joints), static_cast<int>(rows), start.data(), index.data(), value.data(),
                    column_low.data(), column_high.data(), s.leader.data(), row_low.data(), row_high.data());
  model.setOptimizationDirection(direction);
  model.dual();
  if (model.status() != 0) throw Error(fmt::format("CLP did not solve the CCE band's LP (status {})", model.status()));
  const double* x = model.primalColumnSolution();
  mu.assign(x, x + s.joints);
  return model.objectiveValue();
}

// Best-response dynamics on the table from joint 0: U at the pure equilibrium it stops at.
std::optional<double> pure_nash_leader(const StageTable& s) {
  constexpr int kRounds = 1000;
  std::size_t j = 0;
  for (int round = 0; round < kRounds; ++round) {
    bool moved = false;
    for (std::size_t u = 0; u < s.users; ++u) {
      const std::size_t own = j / s.stride[u] % static_cast<std::size_t>(s.count[u]), base = j - own * s.stride[u];
      std::size_t best = own;
      for (int k = 0; k < s.count[u]; ++k) {
        const std::size_t to = base + static_cast<std::size_t>(k) * s.stride[u];
        if (s.payoff[to * s.users + u] > s.payoff[(base + best * s.stride[u]) * s.users + u] + 1e-12) best = k;
      }
      if (best != own) j = base + best * s.stride[u], moved = true;
    }
    if (!moved) return s.leader[j];
  }
  return std::nullopt;
}

}  // namespace

double largest_stage_joint_actions(const StorageGame& game) {
  const std::vector<double> reach = game.chain().reach_probabilities();
  double largest = 0;
  for (int t = 0; t < game.stages(); ++t)
    for (int l = 0; l < game.levels(); ++l) {
      if (reach[static_cast<std::size_t>(t * game.levels() + l)] <= 0) continue;
      double joints = 1;
      for (std::size_t i = 0; i < game.classes(); ++i)
        joints *= std::pow(static_cast<double>(game.action_count(i, t, l, 0)), static_cast<double>(game.count(i)));
      largest = std::max(largest, joints);
    }
  return largest;
}

GameCceBand game_cce_band(const StorageGame& game, std::size_t max_joint_actions) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<double> reach = game.chain().reach_probabilities();
  GameCceBand band;
  band.max_joint_actions = max_joint_actions;
  bool every_nash = true;
  double nash = 0;
  for (int t = 0; t < game.stages(); ++t)
    for (int l = 0; l < game.levels(); ++l) {
      const double p = reach[static_cast<std::size_t>(t * game.levels() + l)];
      if (p <= 0) continue;
      const CceBand stage = stage_cce_band(game, t, l, max_joint_actions);
      std::size_t joints = 1;
      for (int c : stage.action_counts) joints *= static_cast<std::size_t>(c);
      band.stages.push_back({t, l, p, joints, stage.lowest, stage.highest, stage.pure_nash});
      every_nash = every_nash && stage.pure_nash.has_value();
      if (stage.pure_nash) nash += p * *stage.pure_nash;
      band.lowest += p * stage.lowest;
      band.highest += p * stage.highest;
      band.largest_joint_actions = std::max(band.largest_joint_actions, joints);
    }
  if (every_nash) band.pure_nash = nash;
  band.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return band;
}

CceBand stage_cce_band(const StorageGame& game, int t, int l, std::size_t max_joint_actions) {
  const StageTable s = stage_table(game, t, l, max_joint_actions);
  CceBand band;
  band.action_counts = s.count;
  band.highest = solve(s, -1, band.highest_distribution);
  band.lowest = solve(s, 1, band.lowest_distribution);
  band.pure_nash = pure_nash_leader(s);
  return band;
}

}  // namespace smg
