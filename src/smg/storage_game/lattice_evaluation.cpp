#include "smg/storage_game/lattice_evaluation.hpp"

#include <chrono>
#include <span>

#include "smg/storage_game/stage_kernel.hpp"
#include "smg/util/error.hpp"
#include "smg/util/memory_budget.hpp"
#include "smg/util/parallel_for.hpp"
#include "smg/util/process_group.hpp"

namespace smg {

double LatticePass::value(const StorageGame& game, std::size_t i) const {
  double v = own_value[i];
  const std::size_t S = static_cast<std::size_t>(stage_games);
  for (int s = 0; s < stage_games; ++s)
    v -= game.slope(s / game.levels(), s % game.levels()) * own_demand[i * S + static_cast<std::size_t>(s)] *
         others_mean(i, s);
  return v;
}

double LatticePass::bill(const StorageGame& game, std::size_t i) const {
  double v = own_payment[i];
  const std::size_t S = static_cast<std::size_t>(stage_games);
  for (int s = 0; s < stage_games; ++s)
    v += game.slope(s / game.levels(), s % game.levels()) * own_demand[i * S + static_cast<std::size_t>(s)] *
         others_mean(i, s);
  return v;
}

std::vector<double> storage_distribution(const StorageGame& game, const Policy& policy, std::size_t i) {
  return storage_distribution(game, policy.probability.data() + game.probability_index(i, 0, 0, 0), i);
}

std::vector<double> storage_distribution(const StorageGame& game, const double* probabilities, std::size_t i) {
  const std::size_t from = game.probability_index(i, 0, 0, 0);
  const int T = game.stages(), L = game.levels(), B = game.storage_levels(i);
  std::vector<double> out(static_cast<std::size_t>(T * L * B), 0.0);
  for (int l = 0; l < L; ++l)
    out[static_cast<std::size_t>(l * B + game.initial_storage(i))] = game.chain().initial()[l];
  std::vector<double> after(static_cast<std::size_t>(B));
  for (int t = 0; t + 1 < T; ++t)
    for (int l = 0; l < L; ++l) {
      detail::UserMoments m;
      std::fill(after.begin(), after.end(), 0.0);
      detail::user_stage_with(
          game, [&](int b) { return probabilities + (game.probability_index(i, t, l, b) - from); }, i, t, l,
          out.data() + (t * L + l) * B, after.data(), m);
      for (int to = 0; to < L; ++to)
        for (int b = 0; b < B; ++b)
          out[static_cast<std::size_t>(((t + 1) * L + to) * B + b)] +=
              game.chain().transition(t, l, to) * after[static_cast<std::size_t>(b)];
    }
  return out;
}

LatticePass lattice_pass(const StorageGame& game, const Policy& policy) {
  SMG_CHECK(policy.probability.size() == game.probabilities(), "policy size {} vs {}", policy.probability.size(),
            game.probabilities());
  const std::size_t n = game.classes();
  const int T = game.stages(), L = game.levels();
  const std::size_t S = static_cast<std::size_t>(T * L);
  require_memory(static_cast<long double>(n) * S * 2 * sizeof(double),
                 fmt::format("the lattice evaluation ({} classes of identical users × {} stage games)", n, S), "users",
                 "reduce the distinct users (classes) or the stage games");
  LatticePass r;
  r.stage_games = T * L;
  r.reach = game.chain().reach_probabilities();
  r.own_demand.assign(n * S, 0.0);
  r.own_value.assign(n, 0.0);
  r.own_payment.assign(n, 0.0);
  std::vector<double> own_variance(n * S, 0.0);
  const auto classes = static_cast<std::int64_t>(n);
  struct Scratch {
    std::vector<double> joint, next;  // Pr(l, b) at the current and the next stage
  };
  parallel_for_with<Scratch>(
      0, classes, threads_over_classes(game), Schedule::Static, [&](Scratch& scratch, std::int64_t ii) {
        auto& [joint, next] = scratch;
        const auto i = static_cast<std::size_t>(ii);
        const int B = game.storage_levels(i);
        joint.assign(static_cast<std::size_t>(L * B), 0.0);
        next.assign(joint.size(), 0.0);
        for (int l = 0; l < L; ++l)
          joint[static_cast<std::size_t>(l * B + game.initial_storage(i))] = game.chain().initial()[l];
        std::vector<double> after(static_cast<std::size_t>(B));
        double value = 0, payment = 0;
        for (int t = 0; t < T; ++t) {
          std::fill(next.begin(), next.end(), 0.0);
          for (int l = 0; l < L; ++l) {
            detail::UserMoments m;
            std::fill(after.begin(), after.end(), 0.0);
            detail::user_stage(game, policy, i, t, l, joint.data() + l * B, after.data(), m);
            const std::size_t s = static_cast<std::size_t>(t * L + l);
            r.own_demand[i * S + s] = m.demand;
            const double p = r.reach[s];
            own_variance[i * S + s] = p > 0 ? m.demand2 / p - (m.demand / p) * (m.demand / p) : 0.0;
            const double direct = game.slope(t, l) * m.demand2 + game.intercept(t, l) * m.demand;
            value += m.utility - direct;
            payment += direct;
            if (t + 1 < T)
              for (int to = 0; to < L; ++to) {
                const double q = game.chain().transition(t, l, to);
                if (q > 0)
                  for (int b = 0; b < B; ++b)
                    next[static_cast<std::size_t>(to * B + b)] += q * after[static_cast<std::size_t>(b)];
              }
          }
          joint.swap(next);
        }
        r.own_value[i] = value;
        r.own_payment[i] = payment;
      });
  // Fixed-order reductions, each class weighted by its count. A window (a process's classes)
  // continues the sums of the processes before it: the whole game's order of addition.
  std::vector<double> sums(2 * S, 0.0);
  const auto add = [&](std::span<double> x) {
    for (std::size_t i = 0; i < n; ++i) {
      const double w = game.weight(i);
      for (std::size_t s = 0; s < S; ++s) {
        x[s] += w * r.own_demand[i * S + s];
        x[S + s] += w * own_variance[i * S + s];
      }
    }
  };
  if (game.is_window())
    in_rank_order(processes(), sums, add);
  else
    add(sums);
  r.total_demand.assign(sums.begin(), sums.begin() + static_cast<std::ptrdiff_t>(S));
  r.demand_variance.assign(sums.begin() + static_cast<std::ptrdiff_t>(S), sums.end());
  for (std::size_t s = 0; s < S; ++s) r.total_demand[s] = r.reach[s] > 0 ? r.total_demand[s] / r.reach[s] : 0.0;
  return r;
}

ProfileEvaluation evaluate_lattice(const StorageGame& game, const Policy& policy) {
  const auto start = std::chrono::steady_clock::now();
  const LatticePass pass = lattice_pass(game, policy);
  ProfileEvaluation e;
  e.method = EvaluationMethod::Lattice;
  e.exact = demands_depend_only_on_stage(game, policy);
  for (std::size_t i = 0; i < game.classes(); ++i) {
    e.values.push_back(pass.value(game, i));
    e.bills.push_back(pass.bill(game, i));
  }
  double leader = 0;
  for (int t = 0; t < game.stages(); ++t)
    for (int l = 0; l < game.levels(); ++l) {
      const std::size_t s = static_cast<std::size_t>(t * game.levels() + l);
      const double a = game.slope(t, l), b = game.intercept(t, l), D = pass.total_demand[s];
      e.stages.push_back({t, l, game.energy(t, l), pass.reach[s], D, a * D + b});
      if (pass.reach[s] > 0)
        detail::add_sales(e.sales, pass.reach[s], D, pass.demand_variance[s], a, b, game.energy(t, l));
      if (game.leader() && pass.reach[s] > 0)
        leader += pass.reach[s] *
                  expected_stage_leader_payoff(*game.leader(), D, pass.demand_variance[s], a, b, game.energy(t, l));
    }
  if (game.leader()) e.leader_payoff = leader;
  e.nodes = static_cast<std::uint64_t>(pass.stage_games);
  e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return e;
}

}  // namespace smg
