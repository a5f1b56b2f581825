#include "smg/storage_game/no_regret.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "smg/storage_game/cce_gap.hpp"
#include "smg/storage_game/demand_exchange.hpp"
#include "smg/storage_game/learning_journal.hpp"
#include "smg/storage_game/mdp_best_response.hpp"
#include "smg/storage_game/stage_kernel.hpp"
#include "smg/util/error.hpp"
#include "smg/util/memory_budget.hpp"
#include "smg/util/parallel_for.hpp"

namespace smg {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

/// The layout of regret matching's journal state (learning_journal.hpp): "smgcce" 1.
constexpr std::uint64_t kJournalFormat = 0x736d'6763'6365'0001;

void validate(const StorageGame& game, const NoRegretOptions& o) {
  if (o.iterations < 1)
    throw SettingsError("iterations", fmt::format("value {} is not allowed, must be ≥ 1", o.iterations));
  require_start_shape(game, o.tracked, o.initial_policy);
  require_stopping_tolerance("cce_gap_tolerance", o.cce_gap_tolerance, o.cce_gap, "the CCE gap");
}

/// Per action probability: the play, the regrets, the Q-values, the average's numerator and the
/// average; per state the average's denominator; the aggregates; per checkpoint its gap and traces;
/// the journal's (`journal_bytes`, LearningJournal::memory).
void require_run_memory(const StorageGame& game, const NoRegretOptions& o, std::int64_t every,
                        std::size_t tracked_actions, long double journal_bytes) {
  const auto S = static_cast<long double>(game.stages()) * game.levels();
  const long double game_bytes = static_cast<long double>(game.probabilities()) * 5 * sizeof(double) +
                                 static_cast<long double>(game.states()) * sizeof(double) +
                                 static_cast<long double>(game.classes()) * S * 4 * sizeof(double) + journal_bytes;
  const auto checkpoints = static_cast<long double>(learning_checkpoint_count(o.iterations, every));
  const long double per_checkpoint =
      sizeof(std::int64_t) + sizeof(CceGapPoint) + static_cast<long double>(tracked_actions) * sizeof(double);
  require_memory_of_setting(
      game_bytes + checkpoints * per_checkpoint,
      fmt::format("regret matching on {} users in {} classes ({} action probabilities, {} checkpoints)", game.users(),
                  game.classes(), game.probabilities(), static_cast<double>(checkpoints)),
      "iterations", kCheckpointMemoryAdvice);
}

class NoRegretRun {
 public:
  NoRegretRun(const StorageGame& game, const NoRegretOptions& options, const StorageCallbacks& callbacks)
      : game_(game),
        o_(options),
        callbacks_(callbacks),
        n_(game.classes()),
        T_(game.stages()),
        L_(game.levels()),
        S_(static_cast<std::size_t>(T_ * L_)),
        journal_(callbacks.journal, kJournalFormat, game, StorageAlgorithm::NoRegret, options.iterations) {}

  StorageLearning run() {
    const std::int64_t every = resolved_checkpoint_every(game_, o_.checkpoint_every);
    start(every);
    std::size_t next = 0;  // the checkpoints start with 0
    std::int64_t first = 1;
    if (journal_.resuming()) {
      const LearningJournalPosition at = journal_.resume(r_, [this](PacketReader& in) { resume_state(in); });
      first = at.iteration + 1, next = at.next_checkpoint;
      learned_before_ = r_.seconds;
    } else {
      if (checkpoint(0)) return finish(0, 1);
      ++next;
    }
    for (std::int64_t k = first; k <= o_.iterations; ++k) {
      update();  // regrets against π^{k−1}'s aggregate, then π^k
      weight_ = o_.averaging == CceAveraging::Linear ? static_cast<double>(k + 1) : 1.0;
      aggregate();  // π^k's aggregate and state frequencies, into the average
      add_to_mixture();
      if (callbacks_.progress)
        callbacks_.progress(static_cast<std::size_t>(k), static_cast<std::size_t>(o_.iterations));
      if (next < r_.checkpoints.size() && r_.checkpoints[next] == k) {
        if (checkpoint(k)) return finish(k, next + 1);
        ++next;
        save(k, next);
      }
    }
    return finish(o_.iterations, next);
  }

 private:
  void start(std::int64_t every) {
    std::vector<TrackedState> tracked = o_.tracked.empty() ? default_tracked_states(game_) : o_.tracked;
    std::size_t tracked_actions = 0;
    for (const TrackedState& s : tracked)
      tracked_actions += static_cast<std::size_t>(game_.action_count(s.class_index, s.t, s.level, s.b));
    // The journal's state: play, regrets and the average's numerators (per action probability),
    // its denominators (per state).
    require_run_memory(game_, o_, every, tracked_actions,
                       journal_.memory(3 * static_cast<long double>(game_.probabilities()) +
                                       static_cast<long double>(game_.states())));
    r_.algorithm = StorageAlgorithm::NoRegret;
    r_.solver = "RM+MDP";
    r_.variant = "expected";
    r_.certificate = kCceGapCertificate;
    start_learning(game_, o_.iterations, every, tracked, r_);
    play_ = o_.initial_policy.probability.empty() ? Policy::uniform(game_) : o_.initial_policy;
    regret_.assign(game_.probabilities(), 0.0);
    q_.resize(game_.probabilities());
    numerator_.assign(game_.probabilities(), 0.0);
    denominator_.assign(game_.states(), 0.0);
    reach_ = game_.chain().reach_probabilities();
    own_.assign(n_ * S_, 0.0);
    contribution_.resize(n_ * S_);
    totals_.resize(S_);
    r_.beliefs.assign(n_ * S_, 0.0);
    // Not shared between processes (docs/parallel.md): the CCE gap's sums read every iteration's
    // whole profile, so under mpirun every process computes every class, with the same bytes.
    exchange_ = std::make_unique<DemandExchange>(n_);
    if (o_.cce_gap) {
      // The gap's sums need every iteration's profile: "auto" takes the tree only while a walk
      // costs about an iteration (≤ 10^4 nodes, as smg price's checkpoints), else the Markov MDP.
      constexpr std::uint64_t kEveryIterationTreeNodes = 10'000;
      NashConvOptions gap = o_.cce_gap_options;
      if (gap.best_response == BestResponseClass::Auto &&
          game_.tree_nodes(std::min(gap.node_limit, kEveryIterationTreeNodes) + 1) >
              std::min(gap.node_limit, kEveryIterationTreeNodes))
        gap.best_response = BestResponseClass::MarkovMdp;
      play_log_.emplace(game_, gap);
    }
    if (o_.cce_gap_bound) mixture_bound_.emplace(game_, *o_.cce_gap_bound);
    aggregate();
    add_to_mixture();
  }

  /// π^k with its weight into the mixture's CCE gap and its bound.
  void add_to_mixture() {
    if (play_log_) play_log_->add(play_, weight_);
    if (mixture_bound_) mixture_bound_->add(play_, weight_);
  }

  /// The aggregate under the play π: every class's E[d_i; e^t = e] and Pr(t, e, b) by forward
  /// propagation, the totals over classes through the exchange, each class's m_i(t, e) into
  /// r_.beliefs, and π weighted by Pr(t, e, b) into the average policy's sums.
  void aggregate() {
    struct Scratch {
      std::vector<double> joint, next, after;
    };
    parallel_for_with<Scratch>(0, static_cast<std::int64_t>(n_), threads_over_classes(game_),
                               Schedule::Static, [&](Scratch& scratch, std::int64_t ii) {
                                 propagate(static_cast<std::size_t>(ii), scratch.joint, scratch.next, scratch.after);
                               });
    others_expected_demand(game_, 0, n_, own_, reach_, *exchange_, contribution_, totals_, r_.beliefs);
  }

  /// own_[i·S + s] = E[d_i; e^t = e] of a member of class i under the play; adds Pr(t, l, b)·π
  /// to the average's sums.
  void propagate(std::size_t i, std::vector<double>& joint, std::vector<double>& next, std::vector<double>& after) {
    const int B = game_.storage_levels(i);
    joint.assign(static_cast<std::size_t>(L_ * B), 0.0);
    for (int l = 0; l < L_; ++l)
      joint[static_cast<std::size_t>(l * B + game_.initial_storage(i))] = game_.chain().initial()[l];
    after.resize(static_cast<std::size_t>(B));
    for (int t = 0; t < T_; ++t) {
      next.assign(joint.size(), 0.0);
      for (int l = 0; l < L_; ++l) {
        const double* at = joint.data() + l * B;
        for (int b = 0; b < B; ++b) {
          if (at[b] <= 0) continue;
          const double mass = weight_ * at[b];
          denominator_[game_.state_index(i, t, l, b)] += mass;
          const std::size_t p = game_.probability_index(i, t, l, b);
          for (int k = 0; k < game_.action_count(i, t, l, b); ++k)
            numerator_[p + static_cast<std::size_t>(k)] += mass * play_.probability[p + static_cast<std::size_t>(k)];
        }
        detail::UserMoments m;
        std::fill(after.begin(), after.end(), 0.0);
        detail::user_stage(game_, play_, i, t, l, at, t + 1 < T_ ? after.data() : nullptr, m);
        own_[i * S_ + static_cast<std::size_t>(t * L_ + l)] = m.demand;
        if (t + 1 < T_)
          for (int to = 0; to < L_; ++to) {
            const double q = game_.chain().transition(t, l, to);
            if (q > 0)
              for (int b = 0; b < B; ++b)
                next[static_cast<std::size_t>(to * B + b)] += q * after[static_cast<std::size_t>(b)];
          }
      }
      joint.swap(next);
    }
  }

  /// Per class: Q^π against the aggregate, the regrets, and the next play by regret matching.
  void update() {
    parallel_for_with<MdpWorkspace>(0, static_cast<std::int64_t>(n_), threads_over_classes(game_),
                                    Schedule::Static, [&](MdpWorkspace& work, std::int64_t ii) {
                                      const auto i = static_cast<std::size_t>(ii);
                                      const std::size_t base = game_.probability_index(i, 0, 0, 0);
                                      mdp_policy_q_values(game_, i, r_.beliefs.data() + i * S_,
                                                          play_.probability.data() + base, q_.data() + base, work);
                                      for (int t = 0; t < T_; ++t)
                                        for (int l = 0; l < L_; ++l)
                                          for (int b = 0; b < game_.storage_levels(i); ++b)
                                            regret_matching(game_.probability_index(i, t, l, b),
                                                            static_cast<std::size_t>(game_.action_count(i, t, l, b)));
                                    });
  }

  void regret_matching(std::size_t at, std::size_t count) {
    double* regret = regret_.data() + at;
    double* pi = play_.probability.data() + at;
    const double* q = q_.data() + at;
    double value = 0;
    for (std::size_t k = 0; k < count; ++k) value += pi[k] * q[k];
    const bool plus = o_.averaging == CceAveraging::Linear;  // regret matching+
    double positive = 0;
    for (std::size_t k = 0; k < count; ++k) {
      regret[k] += q[k] - value;
      if (plus) regret[k] = std::max(regret[k], 0.0);
      positive += std::max(regret[k], 0.0);
    }
    for (std::size_t k = 0; k < count; ++k)
      pi[k] = positive > 0 ? std::max(regret[k], 0.0) / positive : 1.0 / static_cast<double>(count);
  }

  /// The average policy of π⁰..π^k into r_.policy: Σ_j Pr_j(s)·π^j(s, ·) / Σ_j Pr_j(s), π^k where
  /// no π^j reaches s.
  void average_policy() {
    r_.policy.probability = play_.probability;
    for (std::size_t i = 0; i < n_; ++i)
      for (int t = 0; t < T_; ++t)
        for (int l = 0; l < L_; ++l)
          for (int b = 0; b < game_.storage_levels(i); ++b) {
            const double mass = denominator_[game_.state_index(i, t, l, b)];
            if (mass <= 0) continue;
            const std::size_t p = game_.probability_index(i, t, l, b);
            for (int k = 0; k < game_.action_count(i, t, l, b); ++k)
              r_.policy.probability[p + static_cast<std::size_t>(k)] =
                  numerator_[p + static_cast<std::size_t>(k)] / mass;
          }
  }

  /// Records the average policy's tracked probabilities and the CCE gap of π⁰..π^k; true when
  /// it reaches the tolerance.
  bool checkpoint(std::int64_t k) {
    average_policy();
    record_checkpoint(game_, k, std::nullopt, std::nullopt, callbacks_, r_);
    if (!play_log_) return false;
    const auto started = Clock::now();
    const CceGapResult gap = play_log_->cce_gap();
    r_.cce_gap.push_back(
        {k, gap.sum_over_users, gap.mean_per_user, gap.max_per_user, gap.method_name(), gap.certificate});
    r_.nashconv_seconds += since(started);
    r_.converged = o_.cce_gap_tolerance && gap.mean_per_user <= *o_.cce_gap_tolerance;
    return r_.converged;
  }

  StorageLearning finish(std::int64_t k, std::size_t done) {
    average_policy();
    r_.iterations = k;
    r_.checkpoints.resize(done);
    if (mixture_bound_) {
      const auto started = Clock::now();
      r_.cce_gap_bound = mixture_bound_->bound();
      r_.nashconv_seconds += since(started);
    }
    r_.seconds = learned();
    return std::move(r_);
  }

  /// Seconds of learning: this run's and, resumed, those of the runs before it.
  double learned() const { return learned_before_ + since(started_); }

  /// After the checkpoint of iteration k: the journal's state is the learning so far (with
  /// π^k's aggregate in its beliefs, which the next update reads), the play π^k, the regrets,
  /// the average policy's sums and the empirical play's; the Q-values and the demands are
  /// recomputed by the next iteration.
  void save(std::int64_t k, std::size_t next) {
    r_.seconds = learned();
    journal_.checkpoint(k, next, r_, [this](PacketWriter& out) {
      out.put(play_.probability), out.put(regret_), out.put(numerator_), out.put(denominator_);
      out.put(play_log_.has_value());
      if (play_log_) play_log_->save(out);
      out.put(mixture_bound_.has_value());
      if (mixture_bound_) mixture_bound_->save(out);
    });
  }
  void resume_state(PacketReader& in) {
    const std::size_t probabilities = play_.probability.size(), states = denominator_.size();
    in.get(play_.probability), in.get(regret_), in.get(numerator_), in.get(denominator_);
    SMG_CHECK(play_.probability.size() == probabilities && regret_.size() == probabilities &&
                  numerator_.size() == probabilities && denominator_.size() == states,
              "a journal's regret matching state is of another game");
    bool logged = false;
    in.get(logged);
    SMG_CHECK_EQ(logged, play_log_.has_value());
    if (play_log_) play_log_->restore(in);
    bool bounded = false;
    in.get(bounded);
    SMG_CHECK_EQ(bounded, mixture_bound_.has_value());
    if (mixture_bound_) mixture_bound_->restore(in);
  }

  const StorageGame& game_;
  const NoRegretOptions& o_;
  const StorageCallbacks& callbacks_;
  const Clock::time_point started_ = Clock::now();
  const std::size_t n_;
  const int T_, L_;
  const std::size_t S_;
  StorageLearning r_;
  Policy play_;                       // π^k, the regret-matching play
  std::vector<double> regret_, q_;    // cumulated regrets and current Q-values, per action probability
  std::vector<double> numerator_;     // Σ_j Pr_j(s)·π^j(s, a), per action probability
  std::vector<double> denominator_;   // Σ_j Pr_j(s), per state
  std::vector<double> reach_;         // Pr(e^t = e) per stage game
  std::vector<double> own_;           // E[d_i; e^t = e] per class and stage game
  std::vector<double> contribution_;  // per class: its members' Σ per stage game
  std::vector<double> totals_;        // their totals over classes
  std::unique_ptr<DemandExchange> exchange_;
  std::optional<EmpiricalPlay> play_log_;  // π⁰..π^k for the CCE gap
  std::optional<MixtureRelaxation> mixture_bound_;  // π⁰..π^k along the bound's paths
  double weight_ = 1;                      // the current profile's weight in the mixture
  LearningJournal journal_;
  double learned_before_ = 0;  // seconds learned by the runs before a resumed one
};

}  // namespace

StorageLearning no_regret_learning(const StorageGame& game, const NoRegretOptions& options,
                                   const StorageCallbacks& callbacks) {
  validate(game, options);
  return NoRegretRun(game, options, callbacks).run();
}

std::int64_t NoRegretSolver::checkpoint_count(const StorageGame& game) const {
  return learning_checkpoint_count(options_.iterations, resolved_checkpoint_every(game, options_.checkpoint_every));
}

StorageLearning NoRegretSolver::learn(const StorageGame& game, const StorageStart& start,
                                      const StorageCallbacks& callbacks) const {
  if (start.policy.probability.empty()) return no_regret_learning(game, options_, callbacks);
  NoRegretOptions warm = options_;
  warm.initial_policy = start.policy;
  return no_regret_learning(game, warm, callbacks);
}

}  // namespace smg
