#include "smg/storage_game/fictitious_play.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "smg/storage_game/class_shards.hpp"
#include "smg/storage_game/demand_exchange.hpp"
#include "smg/storage_game/lattice_evaluation.hpp"
#include "smg/storage_game/learning_journal.hpp"
#include "smg/storage_game/mdp_best_response.hpp"
#include "smg/storage_game/monte_carlo_evaluation.hpp"
#include "smg/storage_game/stage_kernel.hpp"
#include "smg/util/error.hpp"
#include "smg/util/memory_budget.hpp"
#include "smg/util/parallel_for.hpp"
#include "smg/util/random.hpp"

namespace smg {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

/// The layout of FP's journal state (learning_journal.hpp): "smgfp" 1.
constexpr std::uint64_t kJournalFormat = 0x736d'6766'7000'0001;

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
  require_start_shape(game, o.tracked, o.initial_policy);
  const std::size_t beliefs = game.classes() * static_cast<std::size_t>(game.stages() * game.levels());
  if (!o.initial_beliefs.empty() && o.initial_beliefs.size() != beliefs)
    throw SettingsError("initial_beliefs", fmt::format("has {} entries, the game has {} (classes × stages × levels)",
                                                       o.initial_beliefs.size(), beliefs));
  if (!(o.time_limit >= 0 && std::isfinite(o.time_limit)))
    throw SettingsError("time_limit",
                        fmt::format("value {} is not allowed, must be > 0 seconds or 0 (no limit)", o.time_limit));
  require_stopping_tolerance("nashconv_tolerance", o.nashconv_tolerance, o.nashconv, "NashConv");
}

/// The memory of a run, checked before anything that grows with the game or the iterations is
/// allocated: the average policy, the best responses, the beliefs and the per-class demands,
/// and per checkpoint the NashConv and the probabilities of the tracked states; the journal's
/// (`journal_bytes`, LearningJournal::memory). The refusal names the setting that makes most of it.
/// `game` is what this process holds (a window of `whole` when the run is sharded); the tracked
/// states are `whole`'s.
void require_run_memory(const StorageGame& game, const StorageGame& whole, const FictitiousPlayOptions& options,
                        std::int64_t every, long double journal_bytes) {
  const std::size_t n = game.classes(), whole_n = whole.classes();
  const int T = game.stages(), L = game.levels();
  const auto S = static_cast<long double>(T) * L;
  const auto checkpoints = static_cast<long double>(learning_checkpoint_count(options.iterations, every));
  long double tracked_actions = 0, tracked_states = 0;
  if (options.tracked.empty()) {
    for (std::size_t i = 0; i < std::min<std::size_t>(whole_n, 8); ++i)  // at most the largest stage game's
      for (int t = 0; t < T; ++t) {
        std::size_t most = 0;
        for (int l = 0; l < L; ++l) most = std::max(most, whole.actions_per_stage(i, t, l));
        tracked_actions += static_cast<long double>(most);
      }
    for (std::size_t i = 0; i < std::min<std::size_t>(whole_n, 8); ++i)
      tracked_states += static_cast<long double>(T) * whole.storage_levels(i);
  } else {
    for (const TrackedState& s : options.tracked)
      tracked_actions += whole.action_count(s.class_index, s.t, s.level, s.b);
    tracked_states = static_cast<long double>(options.tracked.size());
  }
  const long double game_bytes = static_cast<long double>(game.probabilities()) * sizeof(double) +
                                 static_cast<long double>(game.states()) * sizeof(std::int32_t) +
                                 static_cast<long double>(n) * S * 3 * sizeof(double) +
                                 static_cast<long double>(game.level_entries()) * 2 * sizeof(std::int64_t) +
                                 tracked_states * sizeof(ActionTrace) + tracked_actions * sizeof(StorageAction) +
                                 journal_bytes;
  const long double per_checkpoint = sizeof(std::int64_t) + sizeof(NashConvPoint) + 3 * sizeof(void*) * tracked_states +
                                     tracked_actions * sizeof(double);
  const std::string what = fmt::format(
      "FP + MDP on {} users in {} classes ({} action probabilities, {} checkpoints of {} tracked states){}",
      game.users(), n, game.probabilities(), static_cast<double>(checkpoints), static_cast<double>(tracked_states),
      game.is_window() ? fmt::format(", this process's share of {} classes", whole_n) : std::string());
  // The schedule is to blame when the run would fit with its fewest checkpoints (0 and K).
  const long double bytes = game_bytes + checkpoints * per_checkpoint;
  if (game_bytes + 2 * per_checkpoint <= static_cast<long double>(memory_budget().bytes))
    require_memory_of_setting(bytes, what, "iterations", kCheckpointMemoryAdvice);
  else
    require_memory(
        bytes, what, "users",
        "reduce the distinct users (classes), their storage levels, or the checkpoints (`checkpoint_every`)");
}

/// One run of FP + MDP (docs/model.md 4.6): its state, and one member function per step.
class FictitiousPlayRun {
 public:
  FictitiousPlayRun(const StorageGame& game, const FictitiousPlayOptions& options, const StorageCallbacks& callbacks)
      : whole_(game),
        sharded_(options.shard && processes().size() > 1),
        shards_(process_shards(game)),
        window_(sharded_ ? std::optional(process_window(game, shards_)) : std::nullopt),
        game_(window_ ? *window_ : whole_),
        o_(options),
        callbacks_(callbacks),
        n_(game_.classes()),
        T_(game.stages()),
        L_(game.levels()),
        S_(static_cast<std::size_t>(T_ * L_)),
        reach_weighted_(options.averaging == FictitiousPlayAveraging::ReachWeighted),
        path_rng_(options.seed),
        first_(sharded_ ? 0 : shards_.first(processes().rank())),
        last_(sharded_ ? game_.classes() : shards_.last(processes().rank())),
        exchange_(make_demand_exchange(shards_)),
        journal_(callbacks.journal, kJournalFormat, whole_, StorageAlgorithm::FictitiousPlay, options.iterations) {}

  /// start (or the journal's checkpoint); k = 1, 2, …: best responses, beliefs (sampled or
  /// expected), average policy, checkpoint; until K or the NashConv tolerance.
  StorageLearning run() {
    start();
    std::size_t next = 1;  // the next checkpoint; iteration 0 is recorded by start()
    std::int64_t first = 1;
    if (journal_.resuming()) {
      const LearningJournalPosition at = journal_.resume(r_, [this](PacketReader& in) { resume_state(in); });
      first = at.iteration + 1, next = at.next_checkpoint;
      learned_before_ = r_.seconds;
    } else if (checkpoint(0)) {
      return finish(0, next);
    }
    for (std::int64_t k = first;; ++k) {  // ends by the return below (k + 1 may not fit)
      mdp_best_responses(game_, r_.beliefs, best_, first_, last_);
      const double step_k = static_cast<double>(k) + 1 + static_cast<double>(o_.step_offset);
      const double alpha = std::pow(step_k, -o_.policy_step_exponent);
      const double beta = std::pow(step_k, -o_.belief_step_exponent);
      if (o_.variant == FictitiousPlayVariant::Sampled) sampled_beliefs(k, beta);
      if (o_.variant == FictitiousPlayVariant::Expected || reach_weighted_) expected_demands();
      if (o_.variant == FictitiousPlayVariant::Expected) expected_beliefs(beta);
      if (reach_weighted_)
        reach_weighted_average(alpha);
      else
        per_state_average(alpha);
      bool converged = false, out_of_time = false;
      bool checkpointed = false;
      if (next < r_.checkpoints.size() && r_.checkpoints[next] == k) {
        converged = checkpoint(k), ++next, checkpointed = true;
        out_of_time = o_.time_limit > 0 && learned() >= o_.time_limit;
      }
      const auto progress = callbacks_.progress ? callbacks_.progress : o_.progress;
      if (progress) progress(static_cast<std::size_t>(k), static_cast<std::size_t>(o_.iterations));
      if (out_of_time && !converged) r_.time_limit_reached = true;
      if (converged || out_of_time || k == o_.iterations) return finish(k, next);
      if (checkpointed) save(k, next);
    }
  }

 private:
  /// π¹ (uniform or the warm start), beliefs (the midpoint or the warm start), the checkpoint
  /// schedule and the traces, the reach of π¹ for reach-weighted averaging, the work arrays.
  void start() {
    const std::int64_t every = resolved_checkpoint_every(game_, o_.checkpoint_every);
    require_run_memory(game_, whole_, o_, every,
                       journal_.memory(static_cast<long double>(n_) * static_cast<long double>(S_)));
    r_.algorithm = StorageAlgorithm::FictitiousPlay;
    r_.solver = "FP+MDP";
    r_.variant = to_string(o_.variant);
    // A sharded run holds its window's part of a warm start (the whole game's from first_class on).
    const std::size_t offset = game_.class_offset();
    r_.policy = window_start_policy(game_, whole_, o_.initial_policy);
    start_learning(whole_, o_.iterations, every, o_.tracked.empty() ? default_tracked_states(whole_) : o_.tracked, r_);
    if (!o_.initial_beliefs.empty()) {
      r_.beliefs.assign(o_.initial_beliefs.begin() + static_cast<std::ptrdiff_t>(offset * S_),
                        o_.initial_beliefs.begin() + static_cast<std::ptrdiff_t>((offset + n_) * S_));
    } else {  // the mean of a uniform distribution over the others' possible totals (over every class)
      double low = 0, high = 0;
      for (std::size_t i = 0; i < whole_.classes(); ++i)
        low += whole_.weight(i) * whole_.dmin(i), high += whole_.weight(i) * whole_.dmax(i);
      r_.beliefs.resize(n_ * S_);
      for (std::size_t i = 0; i < n_; ++i)
        std::fill_n(r_.beliefs.begin() + static_cast<std::ptrdiff_t>(i * S_), S_,
                    0.5 * ((low - game_.dmin(i)) + (high - game_.dmax(i))));
    }
    // Reach-weighted averaging: Pr(e^t = e_l, b^t = b) per state (state_index) under π^k and π̃^k.
    if (reach_weighted_) {
      average_reach_.resize(game_.states());
      best_reach_.resize(game_.states());
      for (std::size_t i = 0; i < n_; ++i) {
        const std::vector<double> where = storage_distribution(game_, r_.policy, i);
        std::copy(where.begin(), where.end(),
                  average_reach_.begin() + static_cast<std::ptrdiff_t>(game_.state_index(i, 0, 0, 0)));
      }
    }
    reach_ = game_.chain().reach_probabilities();
    if (o_.variant == FictitiousPlayVariant::Sampled) {
      path_.resize(static_cast<std::size_t>(T_));
      row_.resize(static_cast<std::size_t>(L_));
      members_.resize(game_.level_entries());
      next_members_.resize(game_.level_entries());
    }
    own_.resize(n_ * S_);
    contribution_.resize(n_ * S_);
    totals_.resize(S_);
  }

  /// The sampled variant's belief update: one episode with π̃^k. The renewable path e¹, e², …
  /// from the one path stream; every class's members along it by their own lotteries
  /// (class_episode); each observes D_−i^t at the visited (t, e^t): m_i ← (1 − β)·m_i + β·D_−i^t.
  void sampled_beliefs(std::int64_t k, double beta) {
    int l = sample_level(game_.chain().initial(), path_rng_.uniform01());
    for (int t = 0; t < T_; ++t) {
      if (t > 0) {
        for (int to = 0; to < L_; ++to) row_[static_cast<std::size_t>(to)] = game_.chain().transition(t - 1, l, to);
        l = sample_level(row_, path_rng_.uniform01());
      }
      path_[static_cast<std::size_t>(t)] = l;
    }
    const auto T = static_cast<std::size_t>(T_);
    parallel_for(static_cast<std::int64_t>(first_), static_cast<std::int64_t>(last_), parallel_,
                 [&](std::int64_t i) { class_episode(k, static_cast<std::size_t>(i)); });
    const ClassBlock mine{game_.class_offset() + first_, last_ - first_,
                          std::span<const double>(contribution_.data() + first_ * T, (last_ - first_) * T)};
    exchange_->total_demand(whole_.classes(), std::span(&mine, 1), std::span(totals_.data(), T));
    // A member observes D − its own demand; the class's belief takes the members' mean.
    for (std::size_t i = first_; i < last_; ++i)
      for (std::size_t t = 0; t < T; ++t) {
        const std::size_t s = t * static_cast<std::size_t>(L_) + static_cast<std::size_t>(path_[t]);
        r_.beliefs[i * S_ + s] =
            (1 - beta) * r_.beliefs[i * S_ + s] + beta * (totals_[t] - contribution_[i * T + t] / game_.weight(i));
      }
  }

  /// Class i's members along the sampled path: at each stage the members at level b play the
  /// class's action at b, and each member's b' is its own lottery, drawn from the class's stream
  /// (seed, k, key of i) (StorageGame::stream_key: no order of the classes changes it). Writes the members' total
  /// demand per stage to contribution_[i·T + t].
  void class_episode(std::int64_t k, std::size_t i) {
    StreamRng rng(stream_seed(o_.seed, static_cast<std::uint64_t>(k), game_.stream_key(i)));
    const int B = game_.storage_levels(i);
    std::int64_t* at = members_.data() + game_.level_index(i, 0);
    std::int64_t* after = next_members_.data() + game_.level_index(i, 0);
    std::fill(at, at + B, 0);
    at[game_.initial_storage(i)] = game_.count(i);
    for (int t = 0; t < T_; ++t) {
      const int l = path_[static_cast<std::size_t>(t)];
      std::fill(after, after + B, 0);
      double own = 0;  // Σ over the members of their demands
      for (int b = 0; b < B; ++b) {
        const std::int64_t m = at[b];
        if (m == 0) continue;
        const int a = best_.action[game_.state_index(i, t, l, b)];
        own += static_cast<double>(m) * game_.action(i, t, l, b, a).demand;
        // A sure transition draws nothing: ideal storage keeps every member at one level.
        const StorageTransition to = game_.transition(i, t, l, b, a);
        const std::int64_t high = to.p_high > 0 ? rng.binomial(m, to.p_high) : 0;
        after[to.low] += m - high;
        if (high > 0) after[to.low + 1] += high;
      }
      contribution_[i * static_cast<std::size_t>(T_) + static_cast<std::size_t>(t)] = own;
      std::swap(at, after);
    }
  }

  /// E[d_i; e^t = e] (and Pr(l, b)) under the pure π̃_i by forward propagation of Pr(l, b), per class.
  void expected_demands() {
    struct Scratch {
      std::vector<double> joint, next;
    };
    parallel_for_with<Scratch>(static_cast<std::int64_t>(first_), static_cast<std::int64_t>(last_), parallel_,
                               Schedule::Static, [&](Scratch& scratch, std::int64_t ii) {
                                 propagate(static_cast<std::size_t>(ii), scratch.joint, scratch.next);
                               });
  }

  void propagate(std::size_t i, std::vector<double>& joint, std::vector<double>& next) {
    const int B = game_.storage_levels(i), T = T_, L = L_;
    joint.assign(static_cast<std::size_t>(L * B), 0.0);
    for (int l = 0; l < L; ++l)
      joint[static_cast<std::size_t>(l * B + game_.initial_storage(i))] = game_.chain().initial()[l];
    for (int t = 0; t < T; ++t) {
      next.assign(joint.size(), 0.0);
      for (int l = 0; l < L; ++l) {
        double d_mean = 0;
        for (int b = 0; b < B; ++b) {
          const double p = joint[static_cast<std::size_t>(l * B + b)];
          if (reach_weighted_) best_reach_[game_.state_index(i, t, l, b)] = p;
          if (p == 0) continue;
          const int k = best_.action[game_.state_index(i, t, l, b)];
          d_mean += p * game_.action(i, t, l, b, k).demand;
          if (t + 1 < T)
            for (int to = 0; to < L; ++to)
              detail::add_transition(next.data() + to * B, game_.transition(i, t, l, b, k),
                                     p * game_.chain().transition(t, l, to));
        }
        own_[i * S_ + static_cast<std::size_t>(t * L + l)] = d_mean;
      }
      joint.swap(next);
    }
  }

  /// The expected variant's belief update at every reachable (t, e):
  /// m_i ← (1 − β)·m_i + β·E[D_−i^t | e^t = e], the others' total from the exchange.
  void expected_beliefs(double beta) {
    for (std::size_t i = first_; i < last_; ++i)
      for (std::size_t s = 0; s < S_; ++s) contribution_[i * S_ + s] = game_.weight(i) * own_[i * S_ + s];
    const ClassBlock mine{game_.class_offset() + first_, last_ - first_,
                          std::span<const double>(contribution_.data() + first_ * S_, (last_ - first_) * S_)};
    exchange_->total_demand(whole_.classes(), std::span(&mine, 1), std::span(totals_.data(), S_));
    for (std::size_t i = first_; i < last_; ++i)
      for (std::size_t s = 0; s < S_; ++s)
        if (reach_[s] > 0)
          r_.beliefs[i * S_ + s] =
              (1 - beta) * r_.beliefs[i * S_ + s] + beta * (totals_[s] - own_[i * S_ + s]) / reach_[s];
  }

  /// π^{k+1}(s) = [(1 − α)·μ^k(s)·π^k(s) + α·μ̃^k(s)·π̃^k(s)] / μ^{k+1}(s), μ^{k+1} = (1 − α)·μ^k + α·μ̃^k:
  /// the behaviour policy that plays like the mixture (1 − α)·π^k + α·π̃^k of whole strategies.
  /// A state neither reaches keeps the per-state average.
  void reach_weighted_average(double alpha) {
    parallel_for(static_cast<std::int64_t>(first_), static_cast<std::int64_t>(last_), parallel_,
                 [&](std::int64_t ii) {
                   const auto i = static_cast<std::size_t>(ii);
                   for (int t = 0; t < T_; ++t)
                     for (int l = 0; l < L_; ++l)
                       for (int b = 0; b < game_.storage_levels(i); ++b) {
                         const std::size_t s = game_.state_index(i, t, l, b);
                         const double old_weight = (1 - alpha) * average_reach_[s], new_weight = alpha * best_reach_[s];
                         const double total_weight = old_weight + new_weight;
                         const double keep = total_weight > 0 ? old_weight / total_weight : 1 - alpha;
                         double* pi = r_.policy.probability.data() + game_.probability_index(i, t, l, b);
                         for (int a = 0; a < game_.action_count(i, t, l, b); ++a) pi[a] *= keep;
                         pi[best_.action[s]] += 1 - keep;
                         average_reach_[s] = total_weight;
                       }
                 });
  }

  /// π^{k+1} = (1 − α)·π^k + α·π̃^k, kept as π = scale·w: shrinking every state is one
  /// multiplication of `scale`, so an iteration touches one weight per state, not every action.
  void per_state_average(double alpha) {
    scale_ *= 1 - alpha;
    const double add = alpha / scale_;
    parallel_for(
        static_cast<std::int64_t>(first_), static_cast<std::int64_t>(last_), parallel_, [&](std::int64_t ii) {
          const auto i = static_cast<std::size_t>(ii);
          for (int t = 0; t < T_; ++t)
            for (int l = 0; l < L_; ++l)
              for (int b = 0; b < game_.storage_levels(i); ++b)
                r_.policy.probability[game_.probability_index(i, t, l, b) +
                                      static_cast<std::size_t>(best_.action[game_.state_index(i, t, l, b)])] += add;
        });
    if (scale_ < 1e-100) normalise();
  }

  void normalise() {
    if (scale_ == 1) return;
    for (double& w : r_.policy.probability) w *= scale_;
    scale_ = 1;
  }

  /// Records the tracked probabilities and NashConv of π^{k+1} (every process's classes shared
  /// first); true when it reaches the tolerance.
  bool checkpoint(std::int64_t k) {
    normalise();
    if (sharded_)
      return record_sharded_checkpoint(shards_, game_, k,
                                       o_.nashconv ? std::optional(o_.nashconv_options) : std::nullopt,
                                       o_.nashconv_tolerance, callbacks_, r_);
    share_checkpoint_policy(game_, shards_, o_.nashconv, r_);
    return record_checkpoint(game_, k, o_.nashconv ? std::optional(o_.nashconv_options) : std::nullopt,
                             o_.nashconv_tolerance, callbacks_, r_);
  }

  /// Ends after iteration k with the first `done` checkpoints (fewer when stopped at the tolerance).
  StorageLearning finish(std::int64_t k, std::size_t done) {
    r_.iterations = k;
    r_.checkpoints.resize(done);
    normalise();
    if (sharded_) {  // each process keeps its classes
      r_.sharded = true;
      r_.first_class = game_.class_offset();
      r_.last_class = game_.class_offset() + game_.classes();
    } else {
      share_policy(processes(), shards_, game_, r_.policy);
      share_blocks(processes(), shards_, S_, r_.beliefs);
    }
    r_.seconds = learned();
    return std::move(r_);
  }

  /// Seconds of learning: this run's and, resumed, those of the runs before it.
  double learned() const { return learned_before_ + since(started_); }

  /// After the checkpoint of iteration k (π^{k+1} normalised, scale_ = 1): the journal's state
  /// is the learning so far, the path stream and the reach-weighted averaging's reach (the best
  /// responses, demands and episodes are recomputed by the next iteration).
  void save(std::int64_t k, std::size_t next) {
    r_.seconds = learned();
    journal_.checkpoint(k, next, r_, [this](PacketWriter& out) {
      out.put(path_rng_.state());
      out.put(average_reach_);
    });
  }
  void resume_state(PacketReader& in) {
    std::string path_stream;
    in.get(path_stream);
    SMG_CHECK(path_rng_.set_state(path_stream), "a journal's path stream is not an engine's state");
    std::vector<double> reach;
    in.get(reach);
    SMG_CHECK_EQ(reach.size(), average_reach_.size());
    average_reach_ = std::move(reach);
  }

  const StorageGame& whole_;                // the game
  const bool sharded_;                      // each process holds only its classes (options.shard)
  const ClassShards shards_;                // the classes of each process
  const std::optional<StorageGame> window_;  // sharded: this process's classes
  const StorageGame& game_;                 // what this process holds: the window or the whole game
  const FictitiousPlayOptions& o_;
  const StorageCallbacks& callbacks_;
  const Clock::time_point started_ = Clock::now();
  const std::size_t n_;
  const int T_, L_;
  const std::size_t S_;
  const bool reach_weighted_;
  StorageLearning r_;
  double scale_ = 1;                                  // the average policy is scale_·r_.policy.probability
  PurePolicy best_;                                   // π̃^k
  std::vector<double> reach_;                         // Pr(e^t = e) per stage game
  std::vector<double> average_reach_, best_reach_;    // reach-weighted averaging
  Rng path_rng_;                                      // the sampled renewable paths, one stream
  std::vector<int> path_;                             // l^t of the episode
  std::vector<double> row_;                           // a transition row
  std::vector<std::int64_t> members_, next_members_;  // per class and level b (level_index)
  std::vector<double> own_;                           // E[d_i; e^t = e] per class and stage game
  std::vector<double> contribution_;                  // per class: Σ of its members' demands per entry of the exchange
  std::vector<double> totals_;                        // their totals over classes
  std::size_t first_, last_;                          // this process's classes of game_: [first_, last_)
  bool parallel_ = threads_over_classes(game_);  // threads over classes
  std::unique_ptr<DemandExchange> exchange_;
  LearningJournal journal_;
  double learned_before_ = 0;  // seconds learned by the runs before a resumed one
};

}  // namespace

FictitiousPlayVariant parse_fictitious_play_variant(const std::string& name, const std::string& option) {
  return kFictitiousPlayVariants.parse(name, option);
}

std::string to_string(FictitiousPlayVariant v) { return std::string(kFictitiousPlayVariants.name(v)); }

FictitiousPlayAveraging parse_fictitious_play_averaging(const std::string& name, const std::string& option) {
  return kFictitiousPlayAveragings.parse(name, option);
}

std::string to_string(FictitiousPlayAveraging a) { return std::string(kFictitiousPlayAveragings.name(a)); }

std::vector<std::int64_t> fictitious_play_checkpoints(std::int64_t iterations, std::int64_t every) {
  return learning_checkpoints(iterations, every);
}

std::vector<std::int64_t> fictitious_play_checkpoints(const StorageGame& game, const FictitiousPlayOptions& options) {
  return learning_checkpoints(options.iterations, resolved_checkpoint_every(game, options.checkpoint_every));
}

std::int64_t fictitious_play_checkpoint_count(const StorageGame& game, const FictitiousPlayOptions& options) {
  return learning_checkpoint_count(options.iterations, resolved_checkpoint_every(game, options.checkpoint_every));
}

StorageLearning fictitious_play(const StorageGame& game, const FictitiousPlayOptions& options,
                                const StorageCallbacks& callbacks) {
  validate(game, options);
  return FictitiousPlayRun(game, options, callbacks).run();
}

std::int64_t FictitiousPlaySolver::checkpoint_count(const StorageGame& game) const {
  return fictitious_play_checkpoint_count(game, options_);
}

StorageLearning FictitiousPlaySolver::learn(const StorageGame& game, const StorageStart& start,
                                            const StorageCallbacks& callbacks) const {
  if (start.cold()) return fictitious_play(game, options_, callbacks);
  FictitiousPlayOptions warm = options_;
  warm.initial_policy = start.policy;
  warm.initial_beliefs = start.beliefs;
  warm.step_offset = start.step_offset;
  return fictitious_play(game, warm, callbacks);
}

}  // namespace smg
