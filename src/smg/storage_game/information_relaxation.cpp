#include "smg/storage_game/information_relaxation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "smg/storage_game/lattice_evaluation.hpp"
#include "smg/storage_game/mdp_best_response.hpp"
#include "smg/storage_game/storage_learning.hpp"
#include "smg/util/packet.hpp"
#include "smg/storage_game/monte_carlo_evaluation.hpp"
#include "smg/storage_game/stage_kernel.hpp"
#include "smg/util/error.hpp"
#include "smg/util/memory_budget.hpp"
#include "smg/util/parallel_for.hpp"
#include "smg/util/random.hpp"

namespace smg {
namespace {

/// The penalty's tables per class, flat over (t·L + l)·B + b: V̂(t, l, b) and its expectation
/// E[V̂_{t+1}(e', b) | e^t = e_l] (0 at the last stage).
struct PenaltyTables {
  bool on = false;
  ValueFunctions value, expected_next;
  /// Sampled paths only: π's own Markov value U(t, l, b) (docs/model.md 4.8, control variate), else empty.
  ValueFunctions policy_value;
};

PenaltyTables penalty_tables(const StorageGame& game, ValueFunctions value) {
  const int T = game.stages(), L = game.levels();
  PenaltyTables p;
  p.on = true;
  p.expected_next.resize(game.classes());
  for (std::size_t i = 0; i < game.classes(); ++i) {
    const std::size_t B = static_cast<std::size_t>(game.storage_levels(i));
    SMG_CHECK(value[i].size() == static_cast<std::size_t>(T * L) * B, "V̂ of class {} has {} entries, not {}", i + 1,
              value[i].size(), static_cast<std::size_t>(T * L) * B);
    std::vector<double>& next = p.expected_next[i];
    next.assign(value[i].size(), 0.0);
    for (int t = 0; t + 1 < T; ++t)
      for (int l = 0; l < L; ++l)
        for (int to = 0; to < L; ++to) {
          const double q = game.chain().transition(t, l, to);
          if (q <= 0) continue;
          const double* v = value[i].data() + static_cast<std::size_t>((t + 1) * L + to) * B;
          double* out = next.data() + static_cast<std::size_t>(t * L + l) * B;
          for (std::size_t b = 0; b < B; ++b) out[b] += q * v[b];
        }
  }
  p.value = std::move(value);
  return p;
}

/// A weighted mean and the weighted sum of squared deviations from it (Welford's update, Chan's
/// merge): the standard error of a nearly constant per-path gain stays accurate (Σx² − N·mean²
/// would lose it to rounding).
struct RunningMoments {
  double weight = 0, mean = 0, m2 = 0;

  void add(double x, double w) {
    weight += w;
    const double delta = x - mean;
    mean += w / weight * delta;
    m2 += w * delta * (x - mean);
  }
  void merge(const RunningMoments& o) {
    if (o.weight == 0) return;
    const double total = weight + o.weight, delta = o.mean - mean;
    mean += o.weight / total * delta;
    m2 += o.m2 + delta * delta * weight * o.weight / total;
    weight = total;
  }
  /// Of the mean of N equally weighted paths.
  double standard_error(double N) const { return std::sqrt(std::max(0.0, m2 / (N - 1)) / N); }
};

/// Over paths (weight: the path's probability when enumerated, 1 when sampled): every class's
/// gain W − V^ω, W and V^ω, and the per-user mean gain.
struct BoundSums {
  std::vector<RunningMoments> gain, relaxed, value;
  RunningMoments mean;
  std::uint64_t paths = 0;

  explicit BoundSums(std::size_t classes) : gain(classes), relaxed(classes), value(classes) {}
  void add(const BoundSums& o) {
    for (std::size_t i = 0; i < gain.size(); ++i)
      gain[i].merge(o.gain[i]), relaxed[i].merge(o.relaxed[i]), value[i].merge(o.value[i]);
    mean.merge(o.mean), paths += o.paths;
  }
};

/// One path at a time: forward along the path (each class's storage distribution under π, the
/// others' mean demand, the class's expected payoff), then at its end each class's relaxed DP.
class PathWalk {
 public:
  PathWalk(const StorageGame& game, const Policy& policy, const PenaltyTables& penalty)
      : game_(game), policy_(policy), penalty_(penalty), n_(game.classes()), T_(game.stages()) {
    mu_.assign(static_cast<std::size_t>(T_) + 1, std::vector<double>(game.level_entries(), 0.0));
    others_.assign(static_cast<std::size_t>(T_), std::vector<double>(n_, 0.0));
    value_to_.assign(static_cast<std::size_t>(T_) + 1, std::vector<double>(n_, 0.0));
    levels_.assign(static_cast<std::size_t>(T_), 0);
    moments_.resize(n_);
    int widest = 1;
    for (std::size_t i = 0; i < n_; ++i) widest = std::max(widest, game.storage_levels(i));
    const auto B = static_cast<std::size_t>(widest);
    w_next_.resize(B), w_now_.resize(B), continuation_.resize(B), actions_.resize(B);
  }

  /// Resets to the start (stage 1, every class at its initial level).
  void start() {
    std::fill(mu_[0].begin(), mu_[0].end(), 0.0);
    for (std::size_t i = 0; i < n_; ++i) mu_[0][game_.level_index(i, game_.initial_storage(i))] = 1;
  }

  /// Stage t of the path at level l: mu_[t] → mu_[t + 1], the others' means and the payoffs so far.
  void step(int t, int l) {
    const auto tt = static_cast<std::size_t>(t);
    levels_[tt] = l;
    const double a = game_.slope(t, l), b = game_.intercept(t, l);
    std::vector<double>& next = mu_[tt + 1];
    std::fill(next.begin(), next.end(), 0.0);
    double total = 0;
    for (std::size_t i = 0; i < n_; ++i) {
      moments_[i] = {};
      const std::size_t base = game_.level_index(i, 0);
      detail::user_stage(game_, policy_, i, t, l, mu_[tt].data() + base, next.data() + base, moments_[i]);
      total += game_.weight(i) * moments_[i].demand;
    }
    for (std::size_t i = 0; i < n_; ++i) {
      others_[tt][i] = total - moments_[i].demand;  // E[D_−i^t | e¹..e^t]
      value_to_[tt + 1][i] = value_to_[tt][i] + detail::expected_reward(moments_[i], others_[tt][i], a, b);
      if (!penalty_.policy_value.empty()) value_to_[tt + 1][i] -= policy_surprise(i, t);
    }
  }

  /// After the walk of a path: m_−i^t(ω) of class i, and its payoff V_i^ω along it.
  double others(int t, std::size_t i) const { return others_[static_cast<std::size_t>(t)][i]; }
  double value(std::size_t i) const { return value_to_[static_cast<std::size_t>(T_)][i]; }
  /// A path and the others' means along it (`others`[t·n + i]) given rather than walked: then
  /// `relaxed(i)` is the relaxed DP against them.
  void set_path(const int* levels, const double* others) {
    for (int t = 0; t < T_; ++t) {
      const auto tt = static_cast<std::size_t>(t);
      levels_[tt] = levels[tt];
      for (std::size_t i = 0; i < n_; ++i) others_[tt][i] = others[tt * n_ + i];
    }
  }
  double relaxed(std::size_t i) { return relaxed_value(i); }

  /// At the end of a full path of weight w: every class's W_1^ω(b¹) and V^ω added to `sums`.
  void finish(double w, BoundSums& sums) {
    double mean = 0;
    for (std::size_t i = 0; i < n_; ++i) {
      double relaxed = relaxed_value(i);
      // Sampled: less V̂_1(e¹, b¹) − E V̂_1(e, b¹), known before any action (a penalty at t = 0).
      if (penalty_.on && !penalty_.policy_value.empty()) relaxed -= surprise(penalty_.value[i], i, 0, nullptr);
      const double value = value_to_[static_cast<std::size_t>(T_)][i];
      const double gain = relaxed - value;
      sums.gain[i].add(gain, w), sums.relaxed[i].add(relaxed, w), sums.value[i].add(value, w);
      mean += game_.weight(i) * gain;
    }
    sums.mean.add(mean / static_cast<double>(game_.users()), w);
    sums.paths += 1;
  }

 private:
  /// For values v(t, l, b) of class i, ṽ(l) = Σ_b μ(b)·v(t, l, b) (μ the class's distribution at
  /// stage t on this path; the initial level if `mu` is null): ṽ(e^t) − E[ṽ(e) | e^{t−1}] (p¹ at
  /// t = 0), of mean zero given the path before t whatever the deviator does.
  double surprise(const std::vector<double>& v, std::size_t i, int t, const double* mu) const {
    const int L = game_.levels(), B = game_.storage_levels(i);
    auto tilde = [&](int l) {
      const double* row = v.data() + static_cast<std::size_t>((t * L + l) * B);
      if (!mu) return row[game_.initial_storage(i)];
      double x = 0;
      for (int b = 0; b < B; ++b) x += mu[b] * row[b];
      return x;
    };
    double expected = 0;
    for (int l = 0; l < L; ++l) {
      const double q = t == 0 ? game_.chain().initial()[static_cast<std::size_t>(l)]
                              : game_.chain().transition(t - 1, levels_[static_cast<std::size_t>(t) - 1], l);
      if (q > 0) expected += q * tilde(l);
    }
    return tilde(levels_[static_cast<std::size_t>(t)]) - expected;
  }
  /// The control variate of V_i^ω at stage t: π's Markov value's surprise (docs/model.md 4.8).
  double policy_surprise(std::size_t i, int t) const {
    return surprise(penalty_.policy_value[i], i, t, mu_[static_cast<std::size_t>(t)].data() + game_.level_index(i, 0));
  }

  /// W_1^ω(b_i¹) of class i: backward over the path, the penalty in the continuation
  /// (W_{t+1}(b') − V̂_{t+1}(e^{t+1}, b') + E[V̂_{t+1}(e', b') | e^t]).
  double relaxed_value(std::size_t i) {
    const int L = game_.levels(), B = game_.storage_levels(i);
    const auto Bs = static_cast<std::size_t>(B);
    mdp_prepare_stage(game_, i, work_);
    std::fill(w_next_.begin(), w_next_.begin() + B, 0.0);
    for (int t = T_ - 1; t >= 0; --t) {
      const int l = levels_[static_cast<std::size_t>(t)];
      for (int b = 0; b < B; ++b) continuation_[static_cast<std::size_t>(b)] = w_next_[static_cast<std::size_t>(b)];
      if (penalty_.on && t + 1 < T_) {
        const double* expected = penalty_.expected_next[i].data() + static_cast<std::size_t>(t * L + l) * Bs;
        const double* realised = penalty_.value[i].data() +
                                 static_cast<std::size_t>((t + 1) * L + levels_[static_cast<std::size_t>(t) + 1]) * Bs;
        for (std::size_t b = 0; b < Bs; ++b) continuation_[b] += expected[b] - realised[b];
      }
      mdp_stage(game_, i, t, l, others_[static_cast<std::size_t>(t)][i], continuation_.data(), w_now_.data(),
                actions_.data(), work_);
      w_next_.swap(w_now_);
    }
    return w_next_[static_cast<std::size_t>(game_.initial_storage(i))];
  }

  const StorageGame& game_;
  const Policy& policy_;
  const PenaltyTables& penalty_;
  const std::size_t n_;
  const int T_;
  std::vector<std::vector<double>> mu_, others_, value_to_;  // per depth
  std::vector<int> levels_;
  std::vector<detail::UserMoments> moments_;
  std::vector<double> w_next_, w_now_, continuation_;
  std::vector<std::int32_t> actions_;
  MdpWorkspace work_;
};

/// Every positive-probability path, depth first, each weighted by its probability.
void enumerate_paths(const StorageGame& game, PathWalk& walk, int t, int l, double p, BoundSums& sums) {
  walk.step(t, l);
  if (t + 1 == game.stages()) {
    walk.finish(p, sums);
    return;
  }
  for (int to = 0; to < game.levels(); ++to) {
    const double q = game.chain().transition(t, l, to);
    if (q > 0) enumerate_paths(game, walk, t + 1, to, p * q, sums);
  }
}

/// `paths` paths drawn from `rng` as Monte Carlo evaluation draws them (sample_level per stage).
void sample_paths(const StorageGame& game, PathWalk& walk, std::int64_t paths, Rng& rng, BoundSums& sums) {
  const int T = game.stages(), L = game.levels();
  std::vector<double> row(static_cast<std::size_t>(L));
  for (std::int64_t k = 0; k < paths; ++k) {
    walk.start();
    int l = sample_level(game.chain().initial(), rng.uniform01());
    for (int t = 0; t < T; ++t) {
      if (t > 0) {
        for (int to = 0; to < L; ++to) row[static_cast<std::size_t>(to)] = game.chain().transition(t - 1, l, to);
        l = sample_level(row, rng.uniform01());
      }
      walk.step(t, l);
    }
    walk.finish(1, sums);
  }
}

/// Against m_−i(t, e) = E[D_−i^t | e^t = e] (the lattice), per class: the Markov MDP best
/// response's value function and π's own value function in that model, each if asked for.
struct MarkovValues {
  ValueFunctions best, policy;
};

MarkovValues markov_values(const StorageGame& game, const Policy& policy, bool best, bool own) {
  const LatticePass pass = lattice_pass(game, policy);
  const std::size_t n = game.classes();
  const int S = pass.stage_games;
  long double entries = 0;
  for (std::size_t i = 0; i < n; ++i) entries += static_cast<long double>(S) * game.storage_levels(i);
  require_memory(2 * entries * (sizeof(double) + sizeof(std::int32_t)),
                 fmt::format("the information relaxation's value functions ({} states)", static_cast<double>(entries)),
                 "bound", "use `bound_penalty=none`");
  MarkovValues v;
  if (best) v.best.resize(n);
  if (own) v.policy.resize(n);
  const auto classes = static_cast<std::int64_t>(n);
  struct Scratch {
    MdpWorkspace work;
    std::vector<double> belief, q;
    std::vector<std::int32_t> actions;
  };
  parallel_for_with<Scratch>(
      0, classes, threads_over_classes(game), Schedule::Static, [&](Scratch& scratch, std::int64_t ii) {
        const auto i = static_cast<std::size_t>(ii);
        const auto B = static_cast<std::size_t>(game.storage_levels(i));
        scratch.belief.resize(static_cast<std::size_t>(S));
        for (int s = 0; s < S; ++s) scratch.belief[static_cast<std::size_t>(s)] = pass.others_mean(i, s);
        if (best) {
          scratch.actions.resize(static_cast<std::size_t>(S) * B);
          v.best[i].resize(static_cast<std::size_t>(S) * B);
          mdp_best_response(game, i, scratch.belief.data(), scratch.actions.data(), scratch.work, v.best[i].data());
        }
        if (own) {
          // U(t, l, b) = Σ_k π(k | t, l, b)·Q^π(t, l, b, k).
          const std::size_t base = game.probability_index(i, 0, 0, 0);
          const double* pi = policy.probability.data() + base;
          scratch.q.resize(game.class_probabilities(i));
          mdp_policy_q_values(game, i, scratch.belief.data(), pi, scratch.q.data(), scratch.work);
          std::vector<double>& u = v.policy[i];
          u.assign(static_cast<std::size_t>(S) * B, 0.0);
          for (int t = 0; t < game.stages(); ++t)
            for (int l = 0; l < game.levels(); ++l)
              for (std::size_t b = 0; b < B; ++b) {
                const std::size_t at = game.probability_index(i, t, l, static_cast<int>(b)) - base;
                double x = 0;
                for (int k = 0; k < game.action_count(i, t, l, static_cast<int>(b)); ++k)
                  x += pi[at + static_cast<std::size_t>(k)] * scratch.q[at + static_cast<std::size_t>(k)];
                u[static_cast<std::size_t>(t * game.levels() + l) * B + b] = x;
              }
        }
      });
  return v;
}

/// Whether the bound enumerates every path (options.paths, the number of paths).
bool enumerates(const StorageGame& game, const RelaxationBoundOptions& options) {
  const auto limit = static_cast<std::uint64_t>(options.samples);
  return options.paths == RelaxationPaths::Enumerate ||
         (options.paths == RelaxationPaths::Auto && renewable_paths(game, limit + 1) <= limit);
}

/// The bound from its sums over paths.
RelaxationBound bound_from(const StorageGame& game, const BoundSums& sums, bool exact,
                           const RelaxationBoundOptions& options, std::string penalty_name,
                           std::chrono::steady_clock::time_point start) {
  const std::size_t n = game.classes();
  RelaxationBound r;
  r.exact = exact;
  r.paths = sums.paths;
  r.seed = options.seed;
  r.penalty = std::move(penalty_name);
  const double N = static_cast<double>(sums.paths);
  for (std::size_t i = 0; i < n; ++i) {
    r.gains.push_back(sums.gain[i].mean);
    r.gain_standard_errors.push_back(exact ? 0.0 : sums.gain[i].standard_error(N));
    r.relaxed_values.push_back(sums.relaxed[i].mean);
    r.values.push_back(sums.value[i].mean);
    r.sum_over_users += game.weight(i) * r.gains.back();
  }
  r.mean_per_user = r.sum_over_users / static_cast<double>(game.users());
  r.standard_error = exact ? 0.0 : sums.mean.standard_error(N);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

/// Every positive-probability path's levels (path-major) and probability.
void list_paths(const StorageGame& game, int t, int l, double p, std::vector<int>& path, std::vector<int>& levels,
                std::vector<double>& weights) {
  path[static_cast<std::size_t>(t)] = l;
  if (t + 1 == game.stages()) {
    levels.insert(levels.end(), path.begin(), path.end());
    weights.push_back(p);
    return;
  }
  for (int to = 0; to < game.levels(); ++to) {
    const double q = game.chain().transition(t, l, to);
    if (q > 0) list_paths(game, t + 1, to, p * q, path, levels, weights);
  }
}

RelaxationBound run_bound(const StorageGame& game, const Policy& policy, const RelaxationBoundOptions& options,
                          const PenaltyTables& penalty, std::string penalty_name,
                          std::chrono::steady_clock::time_point start) {
  const std::size_t n = game.classes();
  const bool exact = enumerates(game, options);
  BoundSums sums(n);
  if (exact) {
    PathWalk walk(game, policy, penalty);
    for (int l = 0; l < game.levels(); ++l) {
      const double p = game.chain().initial()[static_cast<std::size_t>(l)];
      if (p <= 0) continue;
      walk.start();
      enumerate_paths(game, walk, 0, l, p, sums);
    }
  } else {
    // Blocks of paths with their own streams (Monte Carlo's), summed in block order: the same
    // bytes with any number of threads.
    const std::int64_t blocks = (options.samples + kMonteCarloBlock - 1) / kMonteCarloBlock;
    std::vector<BoundSums> block_sums(static_cast<std::size_t>(blocks), BoundSums(n));
    parallel_for(0, blocks, blocks > 1, Schedule::Dynamic, [&](std::int64_t k) {
      PathWalk walk(game, policy, penalty);
      Rng rng(stream_seed(options.seed, static_cast<std::uint64_t>(k)));
      const std::int64_t paths = std::min(kMonteCarloBlock, options.samples - k * kMonteCarloBlock);
      sample_paths(game, walk, paths, rng, block_sums[static_cast<std::size_t>(k)]);
    });
    for (const BoundSums& s : block_sums) sums.add(s);
  }
  // Enumerated weights are the path probabilities (summing to 1 up to rounding); sampled ones 1 each.
  return bound_from(game, sums, exact, options, std::move(penalty_name), start);
}

/// The policy no walk reads (MixtureRelaxation::bound's walk is given its paths).
const Policy kNoPolicy{};

void check_policy(const StorageGame& game, const Policy& policy, const RelaxationBoundOptions& options) {
  options.validate();
  SMG_CHECK(policy.probability.size() == game.probabilities(), "policy has {} probabilities, game {}",
            policy.probability.size(), game.probabilities());
}

}  // namespace

void RelaxationBoundOptions::validate() const {
  if (samples < 2) throw SettingsError("samples", fmt::format("value {} is not allowed, must be ≥ 2", samples));
}

std::string RelaxationBound::method_name() const {
  return exact ? fmt::format("information relaxation (exact, {} paths, penalty {})", paths, penalty)
               : fmt::format("information relaxation (sampled, {} paths, seed {}, penalty {})", paths, seed, penalty);
}

std::uint64_t renewable_paths(const StorageGame& game, std::uint64_t cap) {
  const int L = game.levels();
  std::vector<std::uint64_t> now(static_cast<std::size_t>(L)), next(static_cast<std::size_t>(L));
  for (int l = 0; l < L; ++l)
    now[static_cast<std::size_t>(l)] = game.chain().initial()[static_cast<std::size_t>(l)] > 0;
  for (int t = 0; t + 1 < game.stages(); ++t) {
    std::fill(next.begin(), next.end(), 0);
    for (int l = 0; l < L; ++l)
      for (int to = 0; to < L; ++to)
        if (game.chain().transition(t, l, to) > 0)
          next[static_cast<std::size_t>(to)] =
              std::min(cap, next[static_cast<std::size_t>(to)] + now[static_cast<std::size_t>(l)]);
    now.swap(next);
  }
  std::uint64_t total = 0;
  for (std::uint64_t x : now) total = std::min(cap, total + x);
  return total;
}

ValueFunctions markov_value_functions(const StorageGame& game, const Policy& policy) {
  return markov_values(game, policy, true, false).best;
}

RelaxationBound information_relaxation_bound(const StorageGame& game, const Policy& policy,
                                             const RelaxationBoundOptions& options) {
  check_policy(game, policy, options);
  const auto start = std::chrono::steady_clock::now();
  const bool markov = options.penalty == RelaxationPenalty::Markov, sampled = !enumerates(game, options);
  MarkovValues values;
  if (markov || sampled) values = markov_values(game, policy, markov, sampled);
  PenaltyTables penalty;
  if (markov) penalty = penalty_tables(game, std::move(values.best));
  penalty.policy_value = std::move(values.policy);
  return run_bound(game, policy, options, penalty, std::string(kRelaxationPenalties.name(options.penalty)), start);
}

RelaxationBound information_relaxation_bound(const StorageGame& game, const Policy& policy,
                                             const RelaxationBoundOptions& options, const ValueFunctions& penalty) {
  check_policy(game, policy, options);
  SMG_CHECK(penalty.size() == game.classes(), "V̂ of {} classes for a game of {}", penalty.size(), game.classes());
  const auto start = std::chrono::steady_clock::now();
  PenaltyTables tables = penalty_tables(game, penalty);
  if (!enumerates(game, options)) tables.policy_value = markov_values(game, policy, false, true).policy;
  return run_bound(game, policy, options, tables, "given", start);
}

MixtureRelaxation::MixtureRelaxation(const StorageGame& game, const RelaxationBoundOptions& options)
    : game_(game), options_(options) {
  options.validate();
  if (options.penalty != RelaxationPenalty::None)
    throw SettingsError("bound_penalty",
                        fmt::format("{} is not built for the CCE gap's bound (a Markov V̂ of the mixture); give none",
                                    kRelaxationPenalties.name(options.penalty)));
  exact_ = enumerates(game, options);
  const int T = game.stages(), L = game.levels();
  const auto paths = static_cast<long double>(exact_ ? renewable_paths(game, static_cast<std::uint64_t>(-1))
                                                     : static_cast<std::uint64_t>(options.samples));
  require_memory(paths * (static_cast<long double>(T) * (sizeof(int) + game.classes() * sizeof(double)) +
                          game.classes() * sizeof(double) + sizeof(double)),
                 fmt::format("the CCE gap bound's per-path sums ({} paths)", static_cast<double>(paths)), "bound",
                 "use fewer `bound_samples`");
  if (exact_) {
    std::vector<int> path(static_cast<std::size_t>(T));
    for (int l = 0; l < L; ++l) {
      const double p = game.chain().initial()[static_cast<std::size_t>(l)];
      if (p > 0) list_paths(game, 0, l, p, path, levels_, path_weight_);
    }
  } else {
    // Monte Carlo's draws (sample_paths): blocks of paths with their own streams.
    std::vector<double> row(static_cast<std::size_t>(L));
    for (std::int64_t k = 0; k * kMonteCarloBlock < options.samples; ++k) {
      Rng rng(stream_seed(options.seed, static_cast<std::uint64_t>(k)));
      const std::int64_t count = std::min(kMonteCarloBlock, options.samples - k * kMonteCarloBlock);
      for (std::int64_t j = 0; j < count; ++j) {
        int l = sample_level(game.chain().initial(), rng.uniform01());
        for (int t = 0; t < T; ++t) {
          if (t > 0) {
            for (int to = 0; to < L; ++to) row[static_cast<std::size_t>(to)] = game.chain().transition(t - 1, l, to);
            l = sample_level(row, rng.uniform01());
          }
          levels_.push_back(l);
        }
        path_weight_.push_back(1);
      }
    }
  }
  others_.assign(path_weight_.size() * static_cast<std::size_t>(T) * game.classes(), 0.0);
  values_.assign(path_weight_.size() * game.classes(), 0.0);
}

void MixtureRelaxation::add(const Policy& profile, double weight) {
  SMG_CHECK(profile.probability.size() == game_.probabilities(), "profile has {} probabilities, game {}",
            profile.probability.size(), game_.probabilities());
  SMG_CHECK(weight > 0 && std::isfinite(weight), "a mixture's weight must be > 0, is {}", weight);
  const int T = game_.stages();
  const std::size_t n = game_.classes();
  const auto paths = static_cast<std::int64_t>(path_weight_.size());
  const PenaltyTables none;
  // Every path's sums are its own: the same bytes with any number of threads.
  parallel_for(0, paths, paths > 1, Schedule::Static, [&](std::int64_t pp) {
    const auto p = static_cast<std::size_t>(pp);
    PathWalk walk(game_, profile, none);
    walk.start();
    for (int t = 0; t < T; ++t) walk.step(t, levels_[p * static_cast<std::size_t>(T) + static_cast<std::size_t>(t)]);
    for (int t = 0; t < T; ++t)
      for (std::size_t i = 0; i < n; ++i)
        others_[(p * static_cast<std::size_t>(T) + static_cast<std::size_t>(t)) * n + i] += weight * walk.others(t, i);
    for (std::size_t i = 0; i < n; ++i) values_[p * n + i] += weight * walk.value(i);
  });
  weight_ += weight;
  ++profiles_;
}

void MixtureRelaxation::save(PacketWriter& out) const {
  out.put(exact_), out.put(profiles_), out.put(weight_), out.put(levels_), out.put(others_), out.put(values_);
}

void MixtureRelaxation::restore(PacketReader& in) {
  bool exact = false;
  std::vector<int> levels;
  std::vector<double> others, values;
  in.get(exact), in.get(profiles_), in.get(weight_), in.get(levels), in.get(others), in.get(values);
  SMG_CHECK(exact == exact_ && levels == levels_ && others.size() == others_.size() && values.size() == values_.size(),
            "a journal's CCE gap bound is of other paths or another game");
  others_ = std::move(others), values_ = std::move(values);
}

RelaxationBound MixtureRelaxation::bound() const {
  SMG_CHECK(profiles_ > 0, "the CCE gap's bound needs at least one profile");
  const auto start = std::chrono::steady_clock::now();
  const int T = game_.stages();
  const std::size_t n = game_.classes(), S = static_cast<std::size_t>(T) * n;
  const PenaltyTables none;
  PathWalk walk(game_, kNoPolicy, none);
  std::vector<double> mean(S);
  BoundSums sums(n);
  for (std::size_t p = 0; p < path_weight_.size(); ++p) {
    for (std::size_t k = 0; k < S; ++k) mean[k] = others_[p * S + k] / weight_;
    walk.set_path(levels_.data() + p * static_cast<std::size_t>(T), mean.data());
    double per_user = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double relaxed = walk.relaxed(i), value = values_[p * n + i] / weight_;
      sums.gain[i].add(relaxed - value, path_weight_[p]);
      sums.relaxed[i].add(relaxed, path_weight_[p]);
      sums.value[i].add(value, path_weight_[p]);
      per_user += game_.weight(i) * (relaxed - value);
    }
    sums.mean.add(per_user / static_cast<double>(game_.users()), path_weight_[p]);
    sums.paths += 1;
  }
  RelaxationBound b = bound_from(game_, sums, exact_, options_,
                                 std::string(kRelaxationPenalties.name(RelaxationPenalty::None)), start);
  b.bounds = kCceGapCertificate;
  return b;
}

}  // namespace smg
