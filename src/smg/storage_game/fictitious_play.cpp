#include "smg/storage_game/fictitious_play.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "smg/storage_game/lattice_evaluation.hpp"
#include "smg/storage_game/mdp_best_response.hpp"
#include "smg/storage_game/monte_carlo_evaluation.hpp"
#include "smg/storage_game/stage_kernel.hpp"
#include "smg/util/error.hpp"
#include "smg/util/memory_budget.hpp"
#include "smg/util/parallel.hpp"
#include "smg/util/random.hpp"

namespace smg {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

constexpr std::uint64_t kEveryIterationNodeLimit = 10'000;

/// checkpoint_every with −1 resolved by the size of the path tree.
std::int64_t checkpoint_every(const StorageGame& game, const FictitiousPlayOptions& options) {
  if (options.checkpoint_every >= 0) return options.checkpoint_every;
  return game.tree_nodes(kEveryIterationNodeLimit + 1) <= kEveryIterationNodeLimit ? 1 : 0;
}

std::vector<TrackedState> default_tracked(const StorageGame& game) {
  const std::vector<double> reach = game.chain().reach_probabilities();
  std::vector<TrackedState> out;
  for (std::size_t i = 0; i < std::min<std::size_t>(game.classes(), 8); ++i)
    for (int t = 0; t < game.stages(); ++t) {
      int best = 0;
      for (int l = 1; l < game.levels(); ++l)
        if (reach[static_cast<std::size_t>(t * game.levels() + l)] >
            reach[static_cast<std::size_t>(t * game.levels() + best)])
          best = l;
      for (int b = 0; b < game.storage_levels(i); ++b) out.push_back({i, t, best, b});
    }
  return out;
}

void validate(const StorageGame& game, const FictitiousPlayOptions& o) {
  if (o.iterations < 1)
    throw SettingsError("iterations", fmt::format("value {} is not allowed, must be ≥ 1", o.iterations));
  for (const auto& [name, rho] : {std::pair{"policy_step_exponent", o.policy_step_exponent},
                                  std::pair{"belief_step_exponent", o.belief_step_exponent}})
    if (!(rho > 0.5 && rho <= 1))
      throw SettingsError(
          name,
          fmt::format("value {} is not allowed; steps k^−ρ need ρ in (0.5, 1] so that Σ steps = ∞ and Σ steps² < ∞",
                      rho));
  if (o.step_offset < 0)
    throw SettingsError("step_offset", fmt::format("value {} is not allowed, must be ≥ 0", o.step_offset));
  for (const TrackedState& s : o.tracked)
    if (s.class_index >= game.classes() || s.t < 0 || s.t >= game.stages() || s.level < 0 || s.level >= game.levels() ||
        s.b < 0 || s.b >= game.storage_levels(s.class_index))
      throw Error("tracked", fmt::format("state (class {}, t {}, level {}, b {}) is not a state of the game",
                                         s.class_index + 1, s.t + 1, s.level + 1, s.b));
  if (!o.initial_policy.probability.empty() && o.initial_policy.probability.size() != game.probabilities())
    throw SettingsError("initial_policy", fmt::format("has {} probabilities, the game's policies have {}",
                                                      o.initial_policy.probability.size(), game.probabilities()));
  const std::size_t beliefs = game.classes() * static_cast<std::size_t>(game.stages() * game.levels());
  if (!o.initial_beliefs.empty() && o.initial_beliefs.size() != beliefs)
    throw SettingsError("initial_beliefs", fmt::format("has {} entries, the game has {} (classes × stages × levels)",
                                                       o.initial_beliefs.size(), beliefs));
  if (o.nashconv_tolerance && !(*o.nashconv_tolerance > 0 && std::isfinite(*o.nashconv_tolerance)))
    throw SettingsError("nashconv_tolerance",
                        fmt::format("value {} is not allowed, must be a finite number > 0", *o.nashconv_tolerance));
  if (o.nashconv_tolerance && !o.nashconv)
    throw SettingsError("nashconv_tolerance",
                        "needs NashConv at the checkpoints; do not combine it with `nashconv=none`");
}

}  // namespace

FictitiousPlayVariant parse_fictitious_play_variant(const std::string& name, const std::string& option) {
  if (name == "sampled") return FictitiousPlayVariant::Sampled;
  if (name == "expected") return FictitiousPlayVariant::Expected;
  throw SettingsError(option, fmt::format("\"{}\" is not known, must be sampled or expected", name));
}

std::string to_string(FictitiousPlayVariant v) { return v == FictitiousPlayVariant::Sampled ? "sampled" : "expected"; }

FictitiousPlayAveraging parse_fictitious_play_averaging(const std::string& name, const std::string& option) {
  if (name == "per-state") return FictitiousPlayAveraging::PerState;
  if (name == "reach-weighted") return FictitiousPlayAveraging::ReachWeighted;
  throw SettingsError(option, fmt::format("\"{}\" is not known, must be per-state or reach-weighted", name));
}

std::string to_string(FictitiousPlayAveraging a) {
  return a == FictitiousPlayAveraging::PerState ? "per-state" : "reach-weighted";
}

std::vector<std::int64_t> fictitious_play_checkpoints(std::int64_t iterations, std::int64_t every) {
  std::vector<std::int64_t> out{0};
  if (every > 0) {
    // k + every may not fit: stop before it would pass `iterations`.
    for (std::int64_t k = every; k <= iterations; k += every) {
      out.push_back(k);
      if (k > iterations - every) break;
    }
  } else {
    for (std::int64_t scale = 1; scale <= iterations; scale *= 10) {
      for (std::int64_t m = 1; m <= 9 && m * scale <= iterations; ++m) out.push_back(m * scale);
      if (scale > iterations / 10) break;
    }
  }
  if (out.back() != iterations) out.push_back(iterations);
  return out;
}

std::vector<std::int64_t> fictitious_play_checkpoints(const StorageGame& game, const FictitiousPlayOptions& options) {
  return fictitious_play_checkpoints(options.iterations, checkpoint_every(game, options));
}

std::string FictitiousPlayResult::brief_report() const {
  std::string nc = "NashConv not computed";
  if (!nashconv.empty()) {
    const ReportedNashConv v = reported_nashconv(nashconv.back().sum_over_users, nashconv.back().mean_per_user);
    nc = fmt::format("NashConv {:.6g} per user ({:.6g} summed over users) at iteration {} ({})", v.mean_per_user,
                     v.sum_over_users, nashconv.back().iteration, nashconv.back().method);
  }
  return fmt::format("FP+MDP ({}): {} iterations, {}", to_string(variant), iterations, nc);
}

FictitiousPlayResult fictitious_play(const StorageGame& game, const FictitiousPlayOptions& options) {
  validate(game, options);
  const auto start = Clock::now();
  const std::size_t n = game.classes();
  const int T = game.stages(), L = game.levels();
  const std::size_t S = static_cast<std::size_t>(T * L);
  const std::vector<double> reach = game.chain().reach_probabilities();

  FictitiousPlayResult r;
  r.variant = options.variant;
  r.averaging = options.averaging;
  r.iterations = options.iterations;
  const std::int64_t every = checkpoint_every(game, options);

  // Memory before allocating: the average policy, the best responses, the beliefs, and per
  // checkpoint the probabilities of the tracked states.
  const long double checkpoints = every > 0 ? static_cast<long double>(options.iterations / every) + 2 : 200;
  long double tracked_actions = 0, tracked_states = 0;
  if (options.tracked.empty()) {
    for (std::size_t i = 0; i < std::min<std::size_t>(n, 8); ++i)  // at most the largest stage game's
      for (int t = 0; t < T; ++t) {
        std::size_t most = 0;
        for (int l = 0; l < L; ++l) most = std::max(most, game.actions_per_stage(i, t, l));
        tracked_actions += static_cast<long double>(most);
      }
    for (std::size_t i = 0; i < std::min<std::size_t>(n, 8); ++i)
      tracked_states += static_cast<long double>(T) * game.storage_levels(i);
  } else {
    for (const TrackedState& s : options.tracked)
      tracked_actions += game.action_count(s.class_index, s.t, s.level, s.b);
    tracked_states = static_cast<long double>(options.tracked.size());
  }
  require_memory(
      static_cast<long double>(game.probabilities()) * sizeof(double) +
          static_cast<long double>(game.states()) * sizeof(std::int32_t) +
          static_cast<long double>(n) * S * 2 * sizeof(double) +
          static_cast<long double>(game.level_entries()) * 2 * sizeof(std::int64_t) +
          checkpoints * (sizeof(std::int64_t) + sizeof(NashConvPoint) + 3 * sizeof(void*) * tracked_states +
                         tracked_actions * sizeof(double)) +
          tracked_states * sizeof(ActionTrace) + tracked_actions * sizeof(StorageAction),
      fmt::format("FP + MDP on {} users in {} classes ({} action probabilities, {} checkpoints of {} tracked states)",
                  game.users(), n, game.probabilities(), static_cast<double>(checkpoints),
                  static_cast<double>(tracked_states)),
      "users", "reduce the distinct users (classes), their storage levels, or the checkpoints (--checkpoint-every)");
  r.policy = options.initial_policy.probability.empty() ? Policy::uniform(game) : options.initial_policy;
  r.schedule = every == 1 ? "every iteration" : every > 1 ? fmt::format("every {} iterations", every) : "log-spaced";
  r.checkpoints = fictitious_play_checkpoints(options.iterations, every);
  std::vector<TrackedState> tracked = options.tracked.empty() ? default_tracked(game) : options.tracked;
  for (const TrackedState& s : tracked) {
    ActionTrace trace{s, {}, {}};
    for (int k = 0; k < game.action_count(s.class_index, s.t, s.level, s.b); ++k)
      trace.actions.push_back(game.action(s.class_index, s.t, s.level, s.b, k));
    r.traces.push_back(std::move(trace));
  }

  // Beliefs: mean of a uniform distribution over the others' possible totals.
  if (!options.initial_beliefs.empty()) {
    r.beliefs = options.initial_beliefs;
  } else {
    double low = 0, high = 0;
    for (std::size_t i = 0; i < n; ++i) low += game.weight(i) * game.dmin(i), high += game.weight(i) * game.dmax(i);
    r.beliefs.resize(n * S);
    for (std::size_t i = 0; i < n; ++i)
      std::fill_n(r.beliefs.begin() + static_cast<std::ptrdiff_t>(i * S), S,
                  0.5 * ((low - game.dmin(i)) + (high - game.dmax(i))));
  }

  double scale = 1;  // the average policy is scale·r.policy.probability
  auto normalise = [&] {
    if (scale == 1) return;
    for (double& w : r.policy.probability) w *= scale;
    scale = 1;
  };
  auto checkpoint = [&](std::int64_t k) {
    normalise();
    for (ActionTrace& trace : r.traces) {
      const double* pi = r.policy.probability.data() + game.probability_index(trace.state.class_index, trace.state.t,
                                                                              trace.state.level, trace.state.b);
      trace.probabilities.emplace_back(pi, pi + trace.actions.size());
    }
    if (!options.nashconv) return;
    const auto nc_start = Clock::now();
    const NashConvResult nc = nash_conv(game, r.policy, options.nashconv_options);
    r.nashconv.push_back({k, nc.sum_over_users, nc.mean_per_user, nc.method_name(), nc.certificate});
    r.nashconv_seconds += since(nc_start);
    r.converged = options.nashconv_tolerance && nc.mean_per_user <= *options.nashconv_tolerance;
  };
  std::size_t next_checkpoint = 0;
  // Stops at the tolerance: the checkpoints are those done, the last is iteration k.
  auto stop = [&](std::int64_t k) {
    r.iterations = k;
    r.checkpoints.resize(next_checkpoint);
    normalise();
    r.seconds = since(start);
  };
  checkpoint(0);
  ++next_checkpoint;
  if (r.converged) {
    stop(0);
    return r;
  }

  // Reach-weighted averaging: Pr(e^t = e_l, b^t = b) per state (state_index) under π^k and π̃^k.
  const bool reach_weighted = options.averaging == FictitiousPlayAveraging::ReachWeighted;
  std::vector<double> average_reach, best_reach;
  if (reach_weighted) {
    average_reach.resize(game.states());
    best_reach.resize(game.states());
    for (std::size_t i = 0; i < n; ++i) {
      const std::vector<double> where = storage_distribution(game, r.policy, i);
      std::copy(where.begin(), where.end(),
                average_reach.begin() + static_cast<std::ptrdiff_t>(game.state_index(i, 0, 0, 0)));
    }
  }

  Rng rng(options.seed);
  PurePolicy best;
  // Sampled episode: members of class i at each level (they share b¹ and, with sure transitions,
  // every later level; lotteries split them), and each class's mean own demand.
  std::vector<std::int64_t> members(game.level_entries()), next_members(game.level_entries());
  std::vector<double> own_demand(n);
  std::vector<double> own(n * S), total(S), row(static_cast<std::size_t>(L));
  const auto classes = static_cast<std::int64_t>(n);
  for (std::int64_t k = 1;; ++k) {  // k = 1..iterations; ends by the break below (k + 1 may not fit)
    mdp_best_responses(game, r.beliefs, best);
    const double step_k = static_cast<double>(k) + 1 + static_cast<double>(options.step_offset);
    const double alpha = std::pow(step_k, -options.policy_step_exponent);
    const double beta = std::pow(step_k, -options.belief_step_exponent);
    if (options.variant == FictitiousPlayVariant::Sampled) {
      std::fill(members.begin(), members.end(), 0);
      for (std::size_t i = 0; i < n; ++i) members[game.level_index(i, game.initial_storage(i))] = game.count(i);
      int l = sample_level(game.chain().initial(), rng.uniform01());
      for (int t = 0; t < T; ++t) {
        if (t > 0) {
          for (int to = 0; to < L; ++to) row[static_cast<std::size_t>(to)] = game.chain().transition(t - 1, l, to);
          l = sample_level(row, rng.uniform01());
        }
        // The members of class i at level b play the class's action at b.
        std::fill(next_members.begin(), next_members.end(), 0);
        double D = 0;
        for (std::size_t i = 0; i < n; ++i) {
          const std::int64_t* at = members.data() + game.level_index(i, 0);
          std::int64_t* after = next_members.data() + game.level_index(i, 0);
          double own = 0;  // Σ over the members of their demands
          for (int b = 0; b < game.storage_levels(i); ++b) {
            const std::int64_t m = at[b];
            if (m == 0) continue;
            const int k = best.action[game.state_index(i, t, l, b)];
            own += static_cast<double>(m) * game.action(i, t, l, b, k).demand;
            // Each member's b' by its own lottery; a sure transition draws nothing, so ideal
            // storage keeps every member at one level and the random stream unchanged.
            const StorageTransition to = game.transition(i, t, l, b, k);
            const std::int64_t high = to.p_high > 0 ? rng.binomial(m, to.p_high) : 0;
            after[to.low] += m - high;
            if (high > 0) after[to.low + 1] += high;
          }
          own_demand[i] = own / game.weight(i);
          D += own;
        }
        const std::size_t s = static_cast<std::size_t>(t * L + l);
        // A member observes D − its own demand; the class's belief takes the members' mean.
        for (std::size_t i = 0; i < n; ++i)
          r.beliefs[i * S + s] = (1 - beta) * r.beliefs[i * S + s] + beta * (D - own_demand[i]);
        members.swap(next_members);
      }
    }
    if (options.variant == FictitiousPlayVariant::Expected || reach_weighted) {
      // E[d_i; e^t = e] (and Pr(l, b)) under the pure π̃_i by forward propagation of Pr(l, b).
      ParallelErrors errors;
#pragma omp parallel if (classes >= kParallelUsers)
      {
        std::vector<double> joint, next;
#pragma omp for schedule(static)
        for (std::int64_t ii = 0; ii < classes; ++ii)
          errors.run([&] {
            const auto i = static_cast<std::size_t>(ii);
            const int B = game.storage_levels(i);
            joint.assign(static_cast<std::size_t>(L * B), 0.0);
            for (int l = 0; l < L; ++l)
              joint[static_cast<std::size_t>(l * B + game.initial_storage(i))] = game.chain().initial()[l];
            for (int t = 0; t < T; ++t) {
              next.assign(joint.size(), 0.0);
              for (int l = 0; l < L; ++l) {
                double d_mean = 0;
                for (int b = 0; b < B; ++b) {
                  const double p = joint[static_cast<std::size_t>(l * B + b)];
                  if (reach_weighted) best_reach[game.state_index(i, t, l, b)] = p;
                  if (p == 0) continue;
                  const int k = best.action[game.state_index(i, t, l, b)];
                  d_mean += p * game.action(i, t, l, b, k).demand;
                  if (t + 1 < T)
                    for (int to = 0; to < L; ++to)
                      detail::add_transition(next.data() + to * B, game.transition(i, t, l, b, k),
                                             p * game.chain().transition(t, l, to));
                }
                own[i * S + static_cast<std::size_t>(t * L + l)] = d_mean;
              }
              joint.swap(next);
            }
          });
      }
      errors.rethrow();
    }
    if (options.variant == FictitiousPlayVariant::Expected) {
      std::fill(total.begin(), total.end(), 0.0);
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t s = 0; s < S; ++s) total[s] += game.weight(i) * own[i * S + s];
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t s = 0; s < S; ++s)
          if (reach[s] > 0)
            r.beliefs[i * S + s] = (1 - beta) * r.beliefs[i * S + s] + beta * (total[s] - own[i * S + s]) / reach[s];
    }
    if (reach_weighted) {
      // π^{k+1}(s) = [(1 − α)·μ^k(s)·π^k(s) + α·μ̃^k(s)·π̃^k(s)] / μ^{k+1}(s), μ^{k+1} = (1 − α)·μ^k + α·μ̃^k:
      // the behaviour policy that plays like the mixture (1 − α)·π^k + α·π̃^k of whole strategies.
      // A state neither reaches keeps the per-state average.
#pragma omp parallel for schedule(static) if (classes >= kParallelUsers)
      for (std::int64_t ii = 0; ii < classes; ++ii) {
        const auto i = static_cast<std::size_t>(ii);
        for (int t = 0; t < T; ++t)
          for (int l = 0; l < L; ++l)
            for (int b = 0; b < game.storage_levels(i); ++b) {
              const std::size_t s = game.state_index(i, t, l, b);
              const double old_weight = (1 - alpha) * average_reach[s], new_weight = alpha * best_reach[s];
              const double total_weight = old_weight + new_weight;
              const double keep = total_weight > 0 ? old_weight / total_weight : 1 - alpha;
              double* pi = r.policy.probability.data() + game.probability_index(i, t, l, b);
              for (int a = 0; a < game.action_count(i, t, l, b); ++a) pi[a] *= keep;
              pi[best.action[s]] += 1 - keep;
              average_reach[s] = total_weight;
            }
      }
    } else {
      // π^{k+1} = (1 − α)·π^k + α·π̃^k, kept as π = scale·w: shrinking every state is one
      // multiplication of `scale`, so an iteration touches one weight per state, not every action.
      scale *= 1 - alpha;
      const double add = alpha / scale;
#pragma omp parallel for schedule(static) if (classes >= kParallelUsers)
      for (std::int64_t ii = 0; ii < classes; ++ii) {
        const auto i = static_cast<std::size_t>(ii);
        for (int t = 0; t < T; ++t)
          for (int l = 0; l < L; ++l)
            for (int b = 0; b < game.storage_levels(i); ++b)
              r.policy.probability[game.probability_index(i, t, l, b) +
                                   static_cast<std::size_t>(best.action[game.state_index(i, t, l, b)])] += add;
      }
      if (scale < 1e-100) normalise();
    }
    if (next_checkpoint < r.checkpoints.size() && r.checkpoints[next_checkpoint] == k) {
      checkpoint(k);
      ++next_checkpoint;
    }
    if (options.progress) options.progress(static_cast<std::size_t>(k), static_cast<std::size_t>(options.iterations));
    if (r.converged) {
      stop(k);
      return r;
    }
    if (k == options.iterations) break;
  }
  normalise();
  r.seconds = since(start);
  return r;
}

}  // namespace smg
