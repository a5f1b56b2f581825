#pragma once
// Internal: what one member of a class does at one stage game (t, l) given its distribution
// over storage levels. Shared by the path-tree, Monte Carlo and lattice evaluations, which
// weight each class by its count in the totals.

#include <algorithm>
#include <cmath>

#include "smg/model/leader_costs.hpp"
#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/storage_game.hpp"

namespace smg::detail {

/// Moments of one member's action at a stage, under a distribution over its storage level.
struct UserMoments {
  double mass = 0;     ///< Σ_b μ(b)
  double demand = 0;   ///< E[d]   (unnormalised: Σ_b μ(b) Σ_k π(k)·d_k)
  double demand2 = 0;  ///< E[d²]
  double utility = 0;  ///< E[H(c) − action cost]
};

/// Adds the lottery b' (StorageGame::transition) with weight p to the distribution `next`.
inline void add_transition(double* next, StorageTransition to, double p) {
  if (to.p_high == 0) {
    next[to.low] += p;
  } else {
    next[to.low] += p * (1 - to.p_high);
    next[to.low + 1] += p * to.p_high;
  }
}

/// E[v(b')] of the lottery b' for values v over the levels.
inline double expected_next(const double* v, StorageTransition to) {
  return to.p_high == 0 ? v[to.low] : v[to.low] + to.p_high * (v[to.low + 1] - v[to.low]);
}

/// Adds a member of class i's moments at (t, l) under μ (its flat levels, storage_levels(i)
/// entries) to `m`; if `next` is not null, adds the distribution of the next level b' to it.
/// `probabilities_at(b)` points at class i's action probabilities at (t, l, b).
template <class ProbabilitiesAt>
inline void user_stage_with(const StorageGame& game, const ProbabilitiesAt& probabilities_at, std::size_t i, int t,
                            int l, const double* mu, double* next, UserMoments& m) {
  const int levels = game.storage_levels(i);
  for (int b = 0; b < levels; ++b) {
    const double w = mu[b];
    if (w == 0) continue;
    m.mass += w;
    const double* pi = probabilities_at(b);
    const int count = game.action_count(i, t, l, b);
    const std::int32_t* demand = game.demands(i, t, l, b);
    const std::int32_t* consumption = game.consumptions(i, t, l, b);
    const StorageTransition* to = game.transitions(i, t, l, b);
    const double* cost = game.action_costs(i, t, l, b);
    for (int k = 0; k < count; ++k) {
      const double p = pi[k] * w;
      if (p == 0) continue;
      m.demand += p * demand[k];
      m.demand2 += p * static_cast<double>(demand[k]) * demand[k];
      m.utility += p * (game.utility(i, consumption[k]) - cost[k]);
      if (next) add_transition(next, to[k], p);
    }
  }
}

inline void user_stage(const StorageGame& game, const Policy& policy, std::size_t i, int t, int l, const double* mu,
                       double* next, UserMoments& m) {
  user_stage_with(
      game, [&](int b) { return policy.probability.data() + game.probability_index(i, t, l, b); }, i, t, l, mu, next,
      m);
}

/// E[P·d_i] at a stage, a member's expected payment (its bill's term, leader/bills.hpp), from its
/// moments and its others' mean demand: a·(E[d²] + E[d]·m_−i) + b·E[d] (the others are
/// independent given the path).
inline double expected_payment(const UserMoments& m, double others_mean, double a, double b) {
  return a * (m.demand2 + m.demand * others_mean) + b * m.demand;
}

/// E[r_i] at a stage (docs/model.md 2.4): E[H(c)] − E[P·d_i].
inline double expected_reward(const UserMoments& m, double others_mean, double a, double b) {
  return m.utility - expected_payment(m, others_mean, a, b);
}

/// Adds p times one stage game's sales (SalesTotals) at total demand D with mean `mean` and
/// variance `variance` given the path, price a·D + b and renewable energy e.
inline void add_sales(SalesTotals& s, double p, double mean, double variance, double a, double b, double e) {
  s.revenue += p * (a * (variance + mean * mean) + b * mean);
  s.surplus += p * std::max(0.0, e - mean);
  s.controllable += p * std::max(0.0, mean - e);
  s.spread += p * 0.5 * std::sqrt(std::max(0.0, variance));
}

}  // namespace smg::detail
