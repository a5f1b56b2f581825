#include "smg/storage_game/fictitious_play.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "smg/model/error.hpp"
#include "smg/storage_game/mdp_best_response.hpp"
#include "smg/storage_game/monte_carlo_evaluation.hpp"
#include "smg/util/random.hpp"

namespace smg {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

constexpr std::uint64_t kEveryIterationNodeLimit = 10'000;

std::vector<TrackedState> default_tracked(const StorageGame& game) {
  const std::vector<double> reach = game.chain().reach_probabilities();
  std::vector<TrackedState> out;
  for (std::size_t i = 0; i < std::min<std::size_t>(game.users(), 8); ++i)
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
  for (const TrackedState& s : o.tracked)
    if (s.user >= game.users() || s.t < 0 || s.t >= game.stages() || s.level < 0 || s.level >= game.levels() ||
        s.b < 0 || s.b >= game.storage_levels(s.user))
      throw Error("tracked", fmt::format("state (user {}, t {}, level {}, b {}) is not a state of the game", s.user + 1,
                                         s.t + 1, s.level + 1, s.b));
  if (!o.initial_policy.probability.empty() && o.initial_policy.probability.size() != game.probabilities())
    throw SettingsError("initial_policy", fmt::format("has {} probabilities, the game's policies have {}",
                                                      o.initial_policy.probability.size(), game.probabilities()));
  const std::size_t beliefs = game.users() * static_cast<std::size_t>(game.stages() * game.levels());
  if (!o.initial_beliefs.empty() && o.initial_beliefs.size() != beliefs)
    throw SettingsError("initial_beliefs", fmt::format("has {} entries, the game has {} (users × stages × levels)",
                                                       o.initial_beliefs.size(), beliefs));
  if (o.step_offset < 0)
    throw SettingsError("step_offset", fmt::format("value {} is not allowed, must be ≥ 0", o.step_offset));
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

std::vector<std::int64_t> fictitious_play_checkpoints(std::int64_t iterations, std::int64_t every) {
  std::vector<std::int64_t> out{0};
  if (every > 0) {
    for (std::int64_t k = every; k <= iterations; k += every) out.push_back(k);
  } else {
    for (std::int64_t scale = 1; scale <= iterations; scale *= 10) {
      for (std::int64_t m = 1; m <= 9 && m * scale <= iterations; ++m) out.push_back(m * scale);
      if (scale > iterations / 10) break;
    }
  }
  if (out.back() != iterations) out.push_back(iterations);
  return out;
}

std::string FictitiousPlayResult::brief_report() const {
  std::string nc = nashconv.empty() ? "NashConv not computed"
                                    : fmt::format("NashConv {:.6g} at iteration {} ({})", nashconv.back().value,
                                                  nashconv.back().iteration, nashconv.back().method);
  return fmt::format("FP+MDP ({}): {} iterations, {}", to_string(variant), iterations, nc);
}

FictitiousPlayResult fictitious_play(const StorageGame& game, const FictitiousPlayOptions& options) {
  validate(game, options);
  const auto start = Clock::now();
  const std::size_t n = game.users();
  const int T = game.stages(), L = game.levels();
  const std::size_t S = static_cast<std::size_t>(T * L);
  const std::vector<double> reach = game.chain().reach_probabilities();

  FictitiousPlayResult r;
  r.variant = options.variant;
  r.iterations = options.iterations;
  r.policy = options.initial_policy.probability.empty() ? Policy::uniform(game) : options.initial_policy;
  std::int64_t every = options.checkpoint_every;
  if (every < 0) every = game.tree_nodes(kEveryIterationNodeLimit + 1) <= kEveryIterationNodeLimit ? 1 : 0;
  r.schedule = every == 1 ? "every iteration" : every > 1 ? fmt::format("every {} iterations", every) : "log-spaced";
  r.checkpoints = fictitious_play_checkpoints(options.iterations, every);
  std::vector<TrackedState> tracked = options.tracked.empty() ? default_tracked(game) : options.tracked;
  for (const TrackedState& s : tracked) {
    ActionTrace trace{s, {}, {}};
    for (int k = 0; k < game.action_count(s.user, s.b); ++k) trace.actions.push_back(game.action(s.user, s.b, k));
    r.traces.push_back(std::move(trace));
  }

  // Beliefs: mean of a uniform distribution over the others' possible totals.
  if (!options.initial_beliefs.empty()) {
    r.beliefs = options.initial_beliefs;
  } else {
    double low = 0, high = 0;
    for (std::size_t i = 0; i < n; ++i) low += game.dmin(i), high += game.dmax(i);
    r.beliefs.resize(n * S);
    for (std::size_t i = 0; i < n; ++i)
      std::fill_n(r.beliefs.begin() + static_cast<std::ptrdiff_t>(i * S), S,
                  0.5 * ((low - game.dmin(i)) + (high - game.dmax(i))));
  }

  double scale = 1;  // the average policy is scale·r.policy.probability
  auto normalise = [&] {
    for (double& w : r.policy.probability) w *= scale;
    scale = 1;
  };
  auto checkpoint = [&](std::int64_t k) {
    normalise();
    for (ActionTrace& trace : r.traces) {
      const double* pi = r.policy.probability.data() +
                         game.probability_index(trace.state.user, trace.state.t, trace.state.level, trace.state.b);
      trace.probabilities.emplace_back(pi, pi + trace.actions.size());
    }
    if (!options.nashconv) return;
    const auto nc_start = Clock::now();
    const NashConvResult nc = nash_conv(game, r.policy, options.nashconv_options);
    r.nashconv.push_back({k, nc.value, nc.method_name(), nc.certificate});
    r.nashconv_seconds += since(nc_start);
    r.converged = options.nashconv_tolerance && nc.value <= *options.nashconv_tolerance;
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

  Rng rng(options.seed);
  PurePolicy best;
  std::vector<std::int32_t> storage(n), demand(n);
  std::vector<double> own(n * S), total(S), row(static_cast<std::size_t>(L));
  const auto users = static_cast<std::int64_t>(n);
  for (std::int64_t k = 1; k <= options.iterations; ++k) {
    mdp_best_responses(game, r.beliefs, best);
    const auto step = static_cast<double>(k + options.step_offset + 1);
    const double alpha = std::pow(step, -options.policy_step_exponent);
    const double beta = std::pow(step, -options.belief_step_exponent);
    if (options.variant == FictitiousPlayVariant::Sampled) {
      for (std::size_t i = 0; i < n; ++i) storage[i] = game.initial_storage(i);
      int l = sample_level(game.chain().initial(), rng.uniform01());
      for (int t = 0; t < T; ++t) {
        if (t > 0) {
          for (int to = 0; to < L; ++to) row[static_cast<std::size_t>(to)] = game.chain().transition(t - 1, l, to);
          l = sample_level(row, rng.uniform01());
        }
        double D = 0;
        for (std::size_t i = 0; i < n; ++i) {
          const StorageAction a = game.action(i, storage[i], best.action[game.state_index(i, t, l, storage[i])]);
          demand[i] = a.demand;
          storage[i] += a.demand - a.consumption;
          D += a.demand;
        }
        const std::size_t s = static_cast<std::size_t>(t * L + l);
        for (std::size_t i = 0; i < n; ++i)
          r.beliefs[i * S + s] = (1 - beta) * r.beliefs[i * S + s] + beta * (D - demand[i]);
      }
    } else {
      // E[d_i; e^t = e] under the pure π̃_i by forward propagation of Pr(l, b).
#pragma omp parallel if (users >= kParallelUsers)
      {
        std::vector<double> joint, next;
#pragma omp for schedule(static)
        for (std::int64_t ii = 0; ii < users; ++ii) {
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
                if (p == 0) continue;
                const StorageAction a = game.action(i, b, best.action[game.state_index(i, t, l, b)]);
                d_mean += p * a.demand;
                if (t + 1 < T)
                  for (int to = 0; to < L; ++to)
                    next[static_cast<std::size_t>(to * B + b + a.demand - a.consumption)] +=
                        p * game.chain().transition(t, l, to);
              }
              own[i * S + static_cast<std::size_t>(t * L + l)] = d_mean;
            }
            joint.swap(next);
          }
        }
      }
      std::fill(total.begin(), total.end(), 0.0);
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t s = 0; s < S; ++s) total[s] += own[i * S + s];
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t s = 0; s < S; ++s)
          if (reach[s] > 0)
            r.beliefs[i * S + s] = (1 - beta) * r.beliefs[i * S + s] + beta * (total[s] - own[i * S + s]) / reach[s];
    }
    // π^{k+1} = (1 − α)·π^k + α·π̃^k, kept as π = scale·w: shrinking every state is one
    // multiplication of `scale`, so an iteration touches one weight per state, not every action.
    scale *= 1 - alpha;
    const double add = alpha / scale;
#pragma omp parallel for schedule(static) if (users >= kParallelUsers)
    for (std::int64_t ii = 0; ii < users; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      for (int t = 0; t < T; ++t)
        for (int l = 0; l < L; ++l)
          for (int b = 0; b < game.storage_levels(i); ++b)
            r.policy.probability[game.probability_index(i, t, l, b) +
                                 static_cast<std::size_t>(best.action[game.state_index(i, t, l, b)])] += add;
    }
    if (scale < 1e-100) normalise();
    if (next_checkpoint < r.checkpoints.size() && r.checkpoints[next_checkpoint] == k) {
      checkpoint(k);
      ++next_checkpoint;
    }
    if (options.progress) options.progress(static_cast<std::size_t>(k), static_cast<std::size_t>(options.iterations));
    if (r.converged) {
      stop(k);
      return r;
    }
  }
  normalise();
  r.seconds = since(start);
  return r;
}

}  // namespace smg
