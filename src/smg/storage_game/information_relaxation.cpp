#include "smg/storage_game/information_relaxation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <span>

#include "smg/storage_game/class_shards.hpp"
#include "smg/storage_game/lattice_evaluation.hpp"
#include "smg/storage_game/mdp_best_response.hpp"
#include "smg/storage_game/monte_carlo_evaluation.hpp"
#include "smg/storage_game/stage_kernel.hpp"
#include "smg/storage_game/storage_learning.hpp"
#include "smg/util/error.hpp"
#include "smg/util/memory_budget.hpp"
#include "smg/util/packet.hpp"
#include "smg/util/parallel_for.hpp"
#include "smg/util/process_group.hpp"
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

/// For values v(t, l, b) of class i, ṽ(l) = Σ_b μ(b)·v(t, l, b) (μ the class's distribution at
/// stage t on the path `levels`; the initial level if `mu` is null): ṽ(e^t) − E[ṽ(e) | e^{t−1}]
/// (p¹ at t = 0), of mean zero given the path before t whatever the deviator does.
double surprise(const StorageGame& game, const std::vector<double>& v, std::size_t i, int t, const double* mu,
                const int* levels) {
  const int L = game.levels(), B = game.storage_levels(i);
  auto tilde = [&](int l) {
    const double* row = v.data() + static_cast<std::size_t>((t * L + l) * B);
    if (!mu) return row[game.initial_storage(i)];
    double x = 0;
    for (int b = 0; b < B; ++b) x += mu[b] * row[b];
    return x;
  };
  double expected = 0;
  for (int l = 0; l < L; ++l) {
    const double q = t == 0 ? game.chain().initial()[static_cast<std::size_t>(l)]
                            : game.chain().transition(t - 1, levels[static_cast<std::size_t>(t) - 1], l);
    if (q > 0) expected += q * tilde(l);
  }
  return tilde(levels[static_cast<std::size_t>(t)]) - expected;
}

/// The relaxed DP's scratch, for classes of at most `levels` storage levels.
struct RelaxedScratch {
  std::vector<double> w_next, w_now, continuation;
  std::vector<std::int32_t> actions;
  MdpWorkspace work;

  void fit(int levels) {
    const auto B = static_cast<std::size_t>(std::max(levels, 1));
    if (w_next.size() < B) w_next.resize(B), w_now.resize(B), continuation.resize(B), actions.resize(B);
  }
};

/// W_1^ω(b_i¹) of class i along the path `levels` against others(t) = m_−i^t(ω): backward over
/// the path, the penalty in the continuation (W_{t+1}(b') − V̂_{t+1}(e^{t+1}, b') + E[V̂_{t+1}(e', b') | e^t]).
template <class Others>
double relaxed_path_value(const StorageGame& game, const PenaltyTables& penalty, std::size_t i, const int* levels,
                          const Others& others, RelaxedScratch& s) {
  const int T = game.stages(), L = game.levels(), B = game.storage_levels(i);
  const auto Bs = static_cast<std::size_t>(B);
  s.fit(B);
  mdp_prepare_stage(game, i, s.work);
  std::fill(s.w_next.begin(), s.w_next.begin() + B, 0.0);
  for (int t = T - 1; t >= 0; --t) {
    const int l = levels[static_cast<std::size_t>(t)];
    for (int b = 0; b < B; ++b) s.continuation[static_cast<std::size_t>(b)] = s.w_next[static_cast<std::size_t>(b)];
    if (penalty.on && t + 1 < T) {
      const double* expected = penalty.expected_next[i].data() + static_cast<std::size_t>(t * L + l) * Bs;
      const double* realised = penalty.value[i].data() +
                               static_cast<std::size_t>((t + 1) * L + levels[static_cast<std::size_t>(t) + 1]) * Bs;
      for (std::size_t b = 0; b < Bs; ++b) s.continuation[b] += expected[b] - realised[b];
    }
    mdp_stage(game, i, t, l, others(t), s.continuation.data(), s.w_now.data(), s.actions.data(), s.work);
    s.w_next.swap(s.w_now);
  }
  return s.w_next[static_cast<std::size_t>(game.initial_storage(i))];
}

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
    scratch_.fit(widest);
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
      if (penalty_.on && !penalty_.policy_value.empty())
        relaxed -= surprise(game_, penalty_.value[i], i, 0, nullptr, levels_.data());
      const double value = value_to_[static_cast<std::size_t>(T_)][i];
      const double gain = relaxed - value;
      sums.gain[i].add(gain, w), sums.relaxed[i].add(relaxed, w), sums.value[i].add(value, w);
      mean += game_.weight(i) * gain;
    }
    sums.mean.add(mean / static_cast<double>(game_.users()), w);
    sums.paths += 1;
  }

 private:
  /// The control variate of V_i^ω at stage t: π's Markov value's surprise (docs/model.md 4.8).
  double policy_surprise(std::size_t i, int t) const {
    return surprise(game_, penalty_.policy_value[i], i, t,
                    mu_[static_cast<std::size_t>(t)].data() + game_.level_index(i, 0), levels_.data());
  }

  double relaxed_value(std::size_t i) {
    return relaxed_path_value(
        game_, penalty_, i, levels_.data(), [&](int t) { return others_[static_cast<std::size_t>(t)][i]; }, scratch_);
  }

  const StorageGame& game_;
  const Policy& policy_;
  const PenaltyTables& penalty_;
  const std::size_t n_;
  const int T_;
  std::vector<std::vector<double>> mu_, others_, value_to_;  // per depth
  std::vector<int> levels_;
  std::vector<detail::UserMoments> moments_;
  RelaxedScratch scratch_;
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
  const int T = game.stages();
  std::vector<double> row;
  std::vector<int> levels(static_cast<std::size_t>(T));
  for (std::int64_t k = 0; k < paths; ++k) {
    walk.start();
    sample_path(game.chain(), rng, row, levels.data());
    for (int t = 0; t < T; ++t) walk.step(t, levels[static_cast<std::size_t>(t)]);
    walk.finish(1, sums);
  }
}

/// Every positive-probability path in enumerate_paths's order (depth first), each with its
/// probability formed as there (p¹(e¹)·q¹·q²·…, left to right), one at a time.
class PathEnumerator {
 public:
  explicit PathEnumerator(const StorageGame& game)
      : game_(game), levels_(static_cast<std::size_t>(game.stages()), -1), prefix_(levels_.size(), 0.0) {}

  /// Moves to the next path; false after the last.
  bool next() {
    const int T = game_.stages(), L = game_.levels();
    int t = started_ ? T - 1 : 0;
    started_ = true;
    while (t >= 0) {
      const auto tt = static_cast<std::size_t>(t);
      int l = levels_[tt] + 1;
      double q = 0;
      for (; l < L; ++l) {
        q = t == 0 ? game_.chain().initial()[static_cast<std::size_t>(l)]
                   : game_.chain().transition(t - 1, levels_[tt - 1], l);
        if (q > 0) break;
      }
      if (l == L) {  // no more paths below stage t − 1's level
        levels_[tt] = -1;
        --t;
        continue;
      }
      levels_[tt] = l;
      prefix_[tt] = t == 0 ? q : prefix_[tt - 1] * q;
      if (t + 1 == T) return true;
      ++t;
    }
    return false;
  }
  const int* levels() const { return levels_.data(); }
  double probability() const { return prefix_.back(); }

 private:
  const StorageGame& game_;
  std::vector<int> levels_;     ///< e¹..e^T of the path (−1 below the stage being advanced)
  std::vector<double> prefix_;  ///< the probability of e¹..e^t
  bool started_ = false;
};

/// A window's paths (a process's classes of the game, StorageGame::window; a collective): per
/// class its walk along each path of a chunk and its relaxed DP, as PathWalk's; the totals over
/// classes at each stage and the users' mean gain per path continue the processes before in rank
/// order (in_rank_order), so that every number has the bits of PathWalk on the whole game.
class WindowPaths {
 public:
  WindowPaths(const StorageGame& game, const Policy& policy, const PenaltyTables& penalty)
      : game_(game), policy_(policy), penalty_(penalty) {}

  /// Paths per chunk (each chunk two exchanges): at most 64, with its walks' moments within about
  /// 16 MB for a process's share of the classes. The same on every process.
  std::size_t chunk() const {
    const std::size_t share = (game_.whole_classes() + static_cast<std::size_t>(processes().size()) - 1) /
                              static_cast<std::size_t>(processes().size());
    const std::size_t per_path =
        std::max<std::size_t>(1, share * static_cast<std::size_t>(game_.stages()) * sizeof(Stage));
    return std::clamp<std::size_t>((std::size_t{1} << 24) / per_path, 1, 64);
  }

  /// Adds `count` paths (levels path-major, `weights` each) to `sums`, in order, as PathWalk::finish does.
  void add(const int* levels, const double* weights, std::size_t count, BoundSums& sums) {
    const std::size_t n = game_.classes(), T = static_cast<std::size_t>(game_.stages());
    const bool control = !penalty_.policy_value.empty();
    stages_.resize(n * count * T);
    // 1. Each class's moments along each path (and π's surprises: sampled paths only).
    parallel_for_with<Walk>(
        0, static_cast<std::int64_t>(n), threads_over_classes(game_), Schedule::Static,
        [&](Walk& w, std::int64_t ii) {
          const auto i = static_cast<std::size_t>(ii);
          const auto B = static_cast<std::size_t>(game_.storage_levels(i));
          for (std::size_t p = 0; p < count; ++p) {
            const int* path = levels + p * T;
            w.mu.assign(B, 0.0);
            w.next.resize(B);
            w.mu[static_cast<std::size_t>(game_.initial_storage(i))] = 1;
            for (std::size_t t = 0; t < T; ++t) {
              Stage& x = stages_[(i * count + p) * T + t];
              x.moments = {};
              std::fill(w.next.begin(), w.next.end(), 0.0);
              detail::user_stage(game_, policy_, i, static_cast<int>(t), path[t], w.mu.data(), w.next.data(),
                                 x.moments);
              x.surprise =
                  control ? surprise(game_, penalty_.policy_value[i], i, static_cast<int>(t), w.mu.data(), path) : 0.0;
              w.mu.swap(w.next);
            }
          }
        });
    // 2. The totals E[D^t | e¹..e^t] over every class, per path and stage, in class order.
    totals_.assign(count * T, 0.0);
    in_rank_order(processes(), totals_, [&](std::span<double> x) {
      for (std::size_t i = 0; i < n; ++i) {
        const double w = game_.weight(i);
        for (std::size_t k = 0; k < count * T; ++k) x[k] += w * stages_[i * count * T + k].moments.demand;
      }
    });
    // 3. Per class and path: V_i^ω, W_1^ω and the gain (each class's moments over paths in path order).
    gains_.resize(n * count);
    parallel_for_with<RelaxedScratch>(
        0, static_cast<std::int64_t>(n), threads_over_classes(game_), Schedule::Static,
        [&](RelaxedScratch& scratch, std::int64_t ii) {
          const auto i = static_cast<std::size_t>(ii);
          for (std::size_t p = 0; p < count; ++p) {
            const int* path = levels + p * T;
            const Stage* x = stages_.data() + (i * count + p) * T;
            const double* total = totals_.data() + p * T;
            double value = 0;
            for (std::size_t t = 0; t < T; ++t) {
              const double a = game_.slope(static_cast<int>(t), path[t]),
                           b = game_.intercept(static_cast<int>(t), path[t]);
              value = value + detail::expected_reward(x[t].moments, total[t] - x[t].moments.demand, a, b);
              if (control) value -= x[t].surprise;
            }
            double relaxed = relaxed_path_value(
                game_, penalty_, i, path,
                [&](int t) {
                  return total[static_cast<std::size_t>(t)] - x[static_cast<std::size_t>(t)].moments.demand;
                },
                scratch);
            if (penalty_.on && control) relaxed -= surprise(game_, penalty_.value[i], i, 0, nullptr, path);
            const double gain = relaxed - value;
            sums.gain[i].add(gain, weights[p]), sums.relaxed[i].add(relaxed, weights[p]),
                sums.value[i].add(value, weights[p]);
            gains_[i * count + p] = gain;
          }
        });
    // 4. The users' mean gain per path, in class order.
    means_.assign(count, 0.0);
    in_rank_order(processes(), means_, [&](std::span<double> x) {
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t p = 0; p < count; ++p) x[p] += game_.weight(i) * gains_[i * count + p];
    });
    for (std::size_t p = 0; p < count; ++p) {
      sums.mean.add(means_[p] / static_cast<double>(game_.whole_users()), weights[p]);
      sums.paths += 1;
    }
  }

 private:
  /// A class's moments at a stage of a path, and π's surprise there (the control variate).
  struct Stage {
    detail::UserMoments moments;
    double surprise = 0;
  };
  struct Walk {
    std::vector<double> mu, next;
  };

  const StorageGame& game_;
  const Policy& policy_;
  const PenaltyTables& penalty_;
  std::vector<Stage> stages_;  ///< [(i·count + p)·T + t]
  std::vector<double> totals_, gains_, means_;
};

/// The bound's sums over paths on a window (WindowPaths): the paths of run_bound in its order,
/// enumerated or sampled (block by block, each block's sums merged in block order).
BoundSums window_sums(const StorageGame& game, const Policy& policy, const RelaxationBoundOptions& options,
                      const PenaltyTables& penalty, bool exact) {
  const std::size_t n = game.classes(), T = static_cast<std::size_t>(game.stages());
  WindowPaths walk(game, policy, penalty);
  const std::size_t chunk = walk.chunk();
  std::vector<int> levels;
  std::vector<double> weights;
  BoundSums sums(n);
  const auto flush = [&](BoundSums& into) {
    walk.add(levels.data(), weights.data(), weights.size(), into);
    levels.clear(), weights.clear();
  };
  if (exact) {
    PathEnumerator paths(game);
    while (paths.next()) {
      levels.insert(levels.end(), paths.levels(), paths.levels() + T);
      weights.push_back(paths.probability());
      if (weights.size() == chunk) flush(sums);
    }
    if (!weights.empty()) flush(sums);
    return sums;
  }
  std::vector<double> row;
  for (std::int64_t k = 0; k * kMonteCarloBlock < options.samples; ++k) {
    // Block k's paths from its own stream, drawn as sample_paths draws them.
    Rng rng(stream_seed(options.seed, static_cast<std::uint64_t>(k)));
    const std::int64_t count = std::min(kMonteCarloBlock, options.samples - k * kMonteCarloBlock);
    BoundSums block(n);
    for (std::int64_t j = 0; j < count; ++j) {
      levels.resize(levels.size() + T);
      sample_path(game.chain(), rng, row, levels.data() + levels.size() - T);
      weights.push_back(1);
      if (weights.size() == chunk) flush(block);
    }
    if (!weights.empty()) flush(block);
    sums.add(block);
  }
  return sums;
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
  }
  // Σ_i count_i·UB_i in class order; a window continues the processes before it.
  const auto add = [&](std::span<double> x) {
    for (std::size_t i = 0; i < n; ++i) x[0] += game.weight(i) * r.gains[i];
  };
  if (game.is_window())
    in_rank_order(processes(), std::span(&r.sum_over_users, 1), add);
  else
    add(std::span(&r.sum_over_users, 1));
  r.mean_per_user = r.sum_over_users / static_cast<double>(game.whole_users());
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
  if (game.is_window())
    return bound_from(game, window_sums(game, policy, options, penalty, exact), exact, options, std::move(penalty_name),
                      start);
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

void share_class_bound(const ProcessGroup& group, const ClassShards& shards, RelaxationBound& bound) {
  SMG_CHECK_EQ(shards.parts(), group.size());
  std::vector<std::size_t> counts;
  for (int r = 0; r < group.size(); ++r) counts.push_back(shards.last(r) - shards.first(r));
  for (std::vector<double>* per_class :
       {&bound.gains, &bound.gain_standard_errors, &bound.relaxed_values, &bound.values}) {
    std::vector<double> all(shards.bounds.back());
    group.all_gather(*per_class, counts, all);
    *per_class = std::move(all);
  }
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
        levels_.resize(levels_.size() + static_cast<std::size_t>(T));
        sample_path(game.chain(), rng, row, levels_.data() + levels_.size() - static_cast<std::size_t>(T));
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
