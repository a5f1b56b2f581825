#include "smg/storage_game/mdp_best_response.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "smg/storage_game/stage_kernel.hpp"
#include "smg/util/error.hpp"
#include "smg/util/parallel_for.hpp"

namespace smg {

namespace {

constexpr double kTie = 1e-12;

// Ideal storage (b' = b + d − c surely, no costs): with s = b + d available, c ∈ [max(0, s − bmax),
// min(cmax, s)] and b' = s − c, so the best consumption depends on s only: g(s) = max_c H(c) +
// E V(e', s − c). Then the best action at b maximises −P·d + g(b + d) over d: O(B·(D + B))
// instead of O(B·D·B).
void ideal_stage(const StorageGame& game, std::size_t i, int t, int l, double m, const double* H,
                 const double* continuation, double* value, std::int32_t* actions, MdpWorkspace& work) {
  const int B = game.storage_levels(i), bmax = B - 1, dmin = game.dmin(i), dmax = game.dmax(i);
  const int cmax = game.cmax(i), smax = bmax + dmax;
  for (int avail = dmin; avail <= smax; ++avail) {
    const int lo = std::max(0, avail - bmax), hi = std::min(cmax, avail);
    double best = -std::numeric_limits<double>::infinity();
    int best_c = lo;
    for (int c = lo; c <= hi; ++c) {
      const double v = H[c] + continuation[avail - c];
      if (c == lo || v > best + kTie * (1 + std::abs(best))) best = v, best_c = c;
    }
    work.best_given_available[static_cast<std::size_t>(avail)] = best;  // −∞ if no c fits
    work.consumption_given_available[static_cast<std::size_t>(avail)] = best_c;
  }
  const double a = game.slope(t, l), price_b = game.intercept(t, l);
  for (int b = 0; b < B; ++b) {
    double best = -std::numeric_limits<double>::infinity();
    int best_k = -1, offset = 0;  // local index of (d, lo(d)) at level b
    for (int d = dmin; d <= dmax; ++d) {
      const int avail = b + d;
      const int lo = std::max(0, avail - bmax), hi = std::min(cmax, avail);
      if (lo > hi) continue;
      const double v = work.best_given_available[static_cast<std::size_t>(avail)] - (a * (d + m) + price_b) * d;
      if (best_k < 0 || v > best + kTie * (1 + std::abs(best)))
        best = v, best_k = offset + work.consumption_given_available[static_cast<std::size_t>(avail)] - lo;
      offset += hi - lo + 1;
    }
    value[b] = best;
    actions[b] = best_k;
  }
}

// Any storage: the lottery and the cost of an action depend on its net purchase j = d − c
// only (StorageGame::net_flows), so per level b first W(j) = E V(e', b'(j)) − cost(j), then
// the best action maximises H(c) + W(d − c) − P·d over the feasible (d, c) in their order.
void general_stage(const StorageGame& game, std::size_t i, int t, int l, double m, const double* H,
                   const double* continuation, double* value, std::int32_t* actions, MdpWorkspace& work) {
  const int B = game.storage_levels(i), dmin = game.dmin(i), dmax = game.dmax(i), cmax = game.cmax(i);
  const double a = game.slope(t, l), price_b = game.intercept(t, l);
  for (int b = 0; b < B; ++b) {
    const StorageGame::NetFlows flows = game.net_flows(i, t, l, b);
    work.flow_value.resize(static_cast<std::size_t>(flows.j_high - flows.j_low + 1));  // W(j)
    double* W = work.flow_value.data() - flows.j_low;
    for (int j = flows.j_low; j <= flows.j_high; ++j)
      W[j] = detail::expected_next(continuation, flows.next[j - flows.j_low]) - flows.cost[j - flows.j_low];
    double best = -std::numeric_limits<double>::infinity();
    int best_k = 0, k = 0;
    for (int d = dmin; d <= dmax; ++d) {
      const int lo = std::max(0, d - flows.j_high), hi = std::min(cmax, d - flows.j_low);
      if (lo > hi) continue;
      const double payment = (a * (d + m) + price_b) * d;
      for (int c = lo; c <= hi; ++c, ++k) {
        const double v = H[c] + W[d - c] - payment;
        if (k == 0 || v > best + kTie * (1 + std::abs(best))) best = v, best_k = k;
      }
    }
    value[b] = best;
    actions[b] = best_k;
  }
}

// E[V_{t+1}(e', b') | e = e_l] for every b' into work.continuation (0 at the last stage).
void continuation_values(const StorageGame& game, std::size_t i, int t, int l, MdpWorkspace& work) {
  const int T = game.stages(), L = game.levels(), B = game.storage_levels(i);
  std::fill(work.continuation.begin(), work.continuation.end(), 0.0);
  if (t + 1 < T)
    for (int to = 0; to < L; ++to) {
      const double q = game.chain().transition(t, l, to);
      if (q > 0)
        for (int b = 0; b < B; ++b)
          work.continuation[static_cast<std::size_t>(b)] += q * work.value_next[static_cast<std::size_t>(to * B + b)];
    }
}

// H(0..max_consumption) of class i into work.utility.
const double* utility_values(const StorageGame& game, std::size_t i, MdpWorkspace& work) {
  // H beyond the largest feasible c is never used (cmax may be far larger).
  const int cmax = game.max_consumption(i);
  work.utility.resize(static_cast<std::size_t>(cmax + 1));
  for (int c = 0; c <= cmax; ++c) work.utility[static_cast<std::size_t>(c)] = game.utility(i, c);
  return work.utility.data();
}

double initial_value(const StorageGame& game, std::size_t i, const MdpWorkspace& work) {
  const int L = game.levels(), B = game.storage_levels(i);
  double value = 0;
  for (int l = 0; l < L; ++l)
    value += game.chain().initial()[l] * work.value_next[static_cast<std::size_t>(l * B + game.initial_storage(i))];
  return value;
}

}  // namespace

double mdp_policy_q_values(const StorageGame& game, std::size_t i, const double* belief, const double* policy,
                           double* q, MdpWorkspace& work) {
  const int T = game.stages(), L = game.levels(), B = game.storage_levels(i);
  const double* H = utility_values(game, i, work);
  const std::size_t width = static_cast<std::size_t>(L * B);
  work.value_next.assign(width, 0.0);
  work.value_now.assign(width, 0.0);
  work.continuation.assign(static_cast<std::size_t>(B), 0.0);
  const std::size_t base = game.probability_index(i, 0, 0, 0);
  for (int t = T - 1; t >= 0; --t) {
    for (int l = 0; l < L; ++l) {
      continuation_values(game, i, t, l, work);
      const double a = game.slope(t, l), price_b = game.intercept(t, l), m = belief[t * L + l];
      for (int b = 0; b < B; ++b) {
        const std::size_t at = game.probability_index(i, t, l, b) - base;
        const int count = game.action_count(i, t, l, b);
        const std::int32_t* demand = game.demands(i, t, l, b);
        const std::int32_t* consumption = game.consumptions(i, t, l, b);
        const StorageTransition* to = game.transitions(i, t, l, b);
        const double* cost = game.action_costs(i, t, l, b);
        double v = 0;
        for (int k = 0; k < count; ++k) {
          const double d = demand[k];
          const double value = H[consumption[k]] - cost[k] - (a * (d + m) + price_b) * d +
                               detail::expected_next(work.continuation.data(), to[k]);
          q[at + static_cast<std::size_t>(k)] = value;
          v += policy[at + static_cast<std::size_t>(k)] * value;
        }
        work.value_now[static_cast<std::size_t>(l * B + b)] = v;
      }
    }
    work.value_next.swap(work.value_now);
  }
  return initial_value(game, i, work);
}

void mdp_prepare_stage(const StorageGame& game, std::size_t i, MdpWorkspace& work) {
  utility_values(game, i, work);
  if (game.ideal_storage(i)) {
    const std::size_t smax = static_cast<std::size_t>(game.storage_levels(i) - 1 + game.dmax(i));
    work.best_given_available.resize(smax + 1);
    work.consumption_given_available.resize(smax + 1);
  }
}

void mdp_stage(const StorageGame& game, std::size_t i, int t, int l, double m, const double* continuation,
               double* value, std::int32_t* actions, MdpWorkspace& work) {
  const double* H = work.utility.data();
  if (game.ideal_storage(i))
    ideal_stage(game, i, t, l, m, H, continuation, value, actions, work);
  else
    general_stage(game, i, t, l, m, H, continuation, value, actions, work);
}

double mdp_best_response(const StorageGame& game, std::size_t i, const double* belief, std::int32_t* actions,
                         MdpWorkspace& work, double* value_function) {
  const int T = game.stages(), L = game.levels(), B = game.storage_levels(i);
  mdp_prepare_stage(game, i, work);
  const std::size_t width = static_cast<std::size_t>(L * B);
  work.value_next.assign(width, 0.0);  // V_{t+1}(l, b); 0 after the last stage
  work.value_now.assign(width, 0.0);
  work.continuation.assign(static_cast<std::size_t>(B), 0.0);
  for (int t = T - 1; t >= 0; --t) {
    for (int l = 0; l < L; ++l) {
      continuation_values(game, i, t, l, work);
      mdp_stage(game, i, t, l, belief[t * L + l], work.continuation.data(), work.value_now.data() + l * B,
                actions + (t * L + l) * B, work);
    }
    if (value_function)
      std::copy(work.value_now.begin(), work.value_now.end(), value_function + static_cast<std::size_t>(t) * width);
    work.value_next.swap(work.value_now);
  }
  return initial_value(game, i, work);
}

std::vector<double> mdp_best_responses(const StorageGame& game, const std::vector<double>& beliefs,
                                       PurePolicy& policy) {
  return mdp_best_responses(game, beliefs, policy, 0, game.classes());
}

std::vector<double> mdp_best_responses(const StorageGame& game, const std::vector<double>& beliefs, PurePolicy& policy,
                                       std::size_t first, std::size_t last) {
  const std::size_t n = game.classes();
  const std::size_t S = static_cast<std::size_t>(game.stages() * game.levels());
  SMG_CHECK(beliefs.size() == n * S, "{} beliefs for {} classes × {} stage games", beliefs.size(), n, S);
  SMG_CHECK(first <= last && last <= n, "classes {}..{} of {}", first, last, n);
  policy.action.resize(game.states());
  std::vector<double> values(n);
  parallel_for_with<MdpWorkspace>(
      static_cast<std::int64_t>(first), static_cast<std::int64_t>(last),
      threads_over_classes(game), Schedule::Static, [&](MdpWorkspace& work, std::int64_t ii) {
        const auto i = static_cast<std::size_t>(ii);
        values[i] = mdp_best_response(game, i, beliefs.data() + i * S,
                                      policy.action.data() + game.state_index(i, 0, 0, 0), work);
      });
  return values;
}

}  // namespace smg
