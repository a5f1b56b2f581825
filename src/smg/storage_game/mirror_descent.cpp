#include "smg/storage_game/mirror_descent.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>

#include "smg/storage_game/class_shards.hpp"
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

/// The layout of OMD's journal state (learning_journal.hpp): "smgomd" 1.
constexpr std::uint64_t kJournalFormat = 0x736d'676f'6d64'0001;

/// The smallest log-probability of a warm start: an action it never plays can come back.
constexpr double kLogFloor = -700;

void validate(const StorageGame& game, const MirrorDescentOptions& o) {
  if (o.iterations < 1)
    throw SettingsError("iterations", fmt::format("value {} is not allowed, must be ≥ 1", o.iterations));
  if (!(o.learning_rate > 0 && std::isfinite(o.learning_rate)))
    throw SettingsError("omd_learning_rate",
                        fmt::format("value {} is not allowed, must be a finite number > 0", o.learning_rate));
  require_start_shape(game, o.tracked, o.initial_policy);
  require_stopping_tolerance("nashconv_tolerance", o.nashconv_tolerance, o.nashconv, "NashConv");
}

/// The policy, the cumulated Q-values y and the Q-values (three numbers per action probability),
/// the aggregates, and per checkpoint its NashConv and tracked probabilities; the journal's
/// (`journal_bytes`, LearningJournal::memory).
void require_run_memory(const StorageGame& game, const MirrorDescentOptions& o, std::int64_t every,
                        std::size_t tracked_actions, long double journal_bytes) {
  const auto S = static_cast<long double>(game.stages()) * game.levels();
  const long double game_bytes = static_cast<long double>(game.probabilities()) * 3 * sizeof(double) +
                                 static_cast<long double>(game.classes()) * S * 3 * sizeof(double) + journal_bytes;
  const auto checkpoints = static_cast<long double>(learning_checkpoint_count(o.iterations, every));
  const long double per_checkpoint =
      sizeof(std::int64_t) + sizeof(NashConvPoint) + static_cast<long double>(tracked_actions) * sizeof(double);
  require_memory_of_setting(game_bytes + checkpoints * per_checkpoint,
                            fmt::format("OMD on {} users in {} classes ({} action probabilities, {} checkpoints){}",
                                        game.users(), game.classes(), game.probabilities(),
                                        static_cast<double>(checkpoints),
                                        game.is_window() ? fmt::format(", this process's share of {} classes",
                                                                       game.whole_classes())
                                                         : std::string()),
                            "iterations", kCheckpointMemoryAdvice);
}

class MirrorDescentRun {
 public:
  MirrorDescentRun(const StorageGame& game, const MirrorDescentOptions& options, const StorageCallbacks& callbacks)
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
        journal_(callbacks.journal, kJournalFormat, whole_, StorageAlgorithm::MirrorDescent, options.iterations) {}

  StorageLearning run() {
    const std::int64_t every = resolved_checkpoint_every(game_, o_.checkpoint_every);
    start(every);
    std::size_t next = 0;  // the checkpoints start with 0
    std::int64_t first = 1;
    if (journal_.resuming()) {
      const LearningJournalPosition at = journal_.resume(r_, [this](PacketReader& in) {
        std::vector<double> y;
        in.get(y);
        SMG_CHECK_EQ(y.size(), y_.size());
        y_ = std::move(y);
      });
      first = at.iteration + 1, next = at.next_checkpoint;
      learned_before_ = r_.seconds;
    } else {
      if (checkpoint(0)) return finish(0, 1);
      ++next;
    }
    for (std::int64_t k = first; k <= o_.iterations; ++k) {
      aggregate();
      update();
      if (callbacks_.progress)
        callbacks_.progress(static_cast<std::size_t>(k), static_cast<std::size_t>(o_.iterations));
      if (next < r_.checkpoints.size() && r_.checkpoints[next] == k) {
        if (checkpoint(k)) return finish(k, next + 1);
        ++next;
        // The journal's state: the learning so far (π^k) and y^k; the aggregate and the
        // Q-values are recomputed from them by the next iteration.
        r_.seconds = learned();
        journal_.checkpoint(k, next, r_, [this](PacketWriter& out) { out.put(y_); });
      }
    }
    return finish(o_.iterations, next);
  }

 private:
  void start(std::int64_t every) {
    std::vector<TrackedState> tracked = o_.tracked.empty() ? default_tracked_states(whole_) : o_.tracked;
    std::size_t tracked_actions = 0;
    for (const TrackedState& s : tracked)
      tracked_actions += static_cast<std::size_t>(whole_.action_count(s.class_index, s.t, s.level, s.b));
    require_run_memory(game_, o_, every, tracked_actions,
                       journal_.memory(static_cast<long double>(game_.probabilities())));
    r_.algorithm = StorageAlgorithm::MirrorDescent;
    r_.solver = "OMD+MDP";
    r_.variant = "expected";
    start_learning(whole_, o_.iterations, every, tracked, r_);
    // A sharded run holds its window's part of a warm start.
    r_.policy = window_start_policy(game_, whole_, o_.initial_policy);
    y_.resize(game_.probabilities());
    if (o_.initial_policy.probability.empty())
      std::fill(y_.begin(), y_.end(), 0.0);
    else  // y⁰ = log π⁰, clipped: softmax(y⁰) = π⁰ up to the clip
      for (std::size_t j = 0; j < y_.size(); ++j)
        y_[j] = r_.policy.probability[j] > 0 ? std::max(kLogFloor, std::log(r_.policy.probability[j])) : kLogFloor;
    q_.resize(game_.probabilities());
    reach_ = game_.chain().reach_probabilities();
    own_.assign(n_ * S_, 0.0);
    contribution_.resize(n_ * S_);
    totals_.resize(S_);
    r_.beliefs.assign(n_ * S_, 0.0);
    exchange_ = make_demand_exchange(shards_);
  }

  /// The aggregate under π: every class's E[d_i; e^t = e] by forward propagation of its
  /// Pr(e, b), the totals over classes through the exchange, and each class's
  /// m_i(t, e) = E[D_−i^t | e^t = e] at every reachable (t, e) into r_.beliefs.
  void aggregate() {
    struct Scratch {
      std::vector<double> joint, next;
    };
    parallel_for_with<Scratch>(static_cast<std::int64_t>(first_), static_cast<std::int64_t>(last_), parallel_,
                               Schedule::Static, [&](Scratch& scratch, std::int64_t ii) {
                                 propagate(static_cast<std::size_t>(ii), scratch.joint, scratch.next);
                               });
    others_expected_demand(game_, first_, last_, own_, reach_, *exchange_, contribution_, totals_, r_.beliefs);
  }

  /// own_[i·S + s] = E[d_i; e^t = e] of a member of class i under its mixed policy.
  void propagate(std::size_t i, std::vector<double>& joint, std::vector<double>& next) {
    const int B = game_.storage_levels(i);
    joint.assign(static_cast<std::size_t>(L_ * B), 0.0);
    for (int l = 0; l < L_; ++l)
      joint[static_cast<std::size_t>(l * B + game_.initial_storage(i))] = game_.chain().initial()[l];
    std::vector<double> after(static_cast<std::size_t>(B));
    for (int t = 0; t < T_; ++t) {
      next.assign(joint.size(), 0.0);
      for (int l = 0; l < L_; ++l) {
        detail::UserMoments m;
        std::fill(after.begin(), after.end(), 0.0);
        detail::user_stage(game_, r_.policy, i, t, l, joint.data() + l * B, t + 1 < T_ ? after.data() : nullptr, m);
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

  /// Per class: Q^π against the aggregate, y ← y + η·Q, π ← softmax(y) at every (t, e, b).
  void update() {
    const auto S = S_;
    parallel_for_with<MdpWorkspace>(static_cast<std::int64_t>(first_), static_cast<std::int64_t>(last_), parallel_,
                                    Schedule::Static, [&](MdpWorkspace& work, std::int64_t ii) {
                                      const auto i = static_cast<std::size_t>(ii);
                                      const std::size_t base = game_.probability_index(i, 0, 0, 0);
                                      mdp_policy_q_values(game_, i, r_.beliefs.data() + i * S,
                                                          r_.policy.probability.data() + base, q_.data() + base, work);
                                      for (int t = 0; t < T_; ++t)
                                        for (int l = 0; l < L_; ++l)
                                          for (int b = 0; b < game_.storage_levels(i); ++b) {
                                            const std::size_t at = game_.probability_index(i, t, l, b);
                                            softmax_step(at, static_cast<std::size_t>(game_.action_count(i, t, l, b)));
                                          }
                                    });
  }

  void softmax_step(std::size_t at, std::size_t count) {
    double* y = y_.data() + at;
    double* pi = r_.policy.probability.data() + at;
    const double* q = q_.data() + at;
    double top = -std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < count; ++k) {
      y[k] += o_.learning_rate * q[k];
      top = std::max(top, y[k]);
    }
    double sum = 0;
    for (std::size_t k = 0; k < count; ++k) sum += pi[k] = std::exp(y[k] - top);
    for (std::size_t k = 0; k < count; ++k) pi[k] /= sum;
  }

  /// Records the tracked probabilities and NashConv of π^k (every process's classes shared
  /// first); true when it reaches the tolerance.
  bool checkpoint(std::int64_t k) {
    if (sharded_)
      return record_sharded_checkpoint(shards_, game_, k,
                                       o_.nashconv ? std::optional(o_.nashconv_options) : std::nullopt,
                                       o_.nashconv_tolerance, callbacks_, r_);
    share_checkpoint_policy(game_, shards_, o_.nashconv, r_);
    return record_checkpoint(game_, k, o_.nashconv ? std::optional(o_.nashconv_options) : std::nullopt,
                             o_.nashconv_tolerance, callbacks_, r_);
  }

  StorageLearning finish(std::int64_t k, std::size_t done) {
    aggregate();  // the beliefs handed back describe the final policy
    if (sharded_) {  // each process keeps its classes
      r_.sharded = true;
      r_.first_class = game_.class_offset();
      r_.last_class = game_.class_offset() + game_.classes();
    } else {
      share_policy(processes(), shards_, game_, r_.policy);
      share_blocks(processes(), shards_, S_, r_.beliefs);
    }
    r_.iterations = k;
    r_.checkpoints.resize(done);
    r_.seconds = learned();
    return std::move(r_);
  }

  /// Seconds of learning: this run's and, resumed, those of the runs before it.
  double learned() const { return learned_before_ + since(started_); }

  const StorageGame& whole_;                 // the game
  const bool sharded_;                       // each process holds only its classes (options.shard)
  const ClassShards shards_;                 // the classes of each process
  const std::optional<StorageGame> window_;  // sharded: this process's classes
  const StorageGame& game_;                  // what this process holds: the window or the whole game
  const MirrorDescentOptions& o_;
  const StorageCallbacks& callbacks_;
  const Clock::time_point started_ = Clock::now();
  const std::size_t n_;
  const int T_, L_;
  const std::size_t S_;
  StorageLearning r_;
  std::vector<double> y_, q_;         // cumulated and current Q-values, per action probability
  std::vector<double> reach_;         // Pr(e^t = e) per stage game
  std::vector<double> own_;           // E[d_i; e^t = e] per class and stage game
  std::vector<double> contribution_;  // per class: its members' Σ per stage game
  std::vector<double> totals_;        // their totals over classes
  const std::size_t first_ = sharded_ ? 0 : shards_.first(processes().rank());  // this process's classes of game_
  const std::size_t last_ = sharded_ ? game_.classes() : shards_.last(processes().rank());
  const bool parallel_ = threads_over_classes(game_);  // threads over classes
  std::unique_ptr<DemandExchange> exchange_;
  LearningJournal journal_;
  double learned_before_ = 0;  // seconds learned by the runs before a resumed one
};

}  // namespace

StorageLearning mirror_descent(const StorageGame& game, const MirrorDescentOptions& options,
                               const StorageCallbacks& callbacks) {
  validate(game, options);
  return MirrorDescentRun(game, options, callbacks).run();
}

std::int64_t MirrorDescentSolver::checkpoint_count(const StorageGame& game) const {
  return learning_checkpoint_count(options_.iterations, resolved_checkpoint_every(game, options_.checkpoint_every));
}

StorageLearning MirrorDescentSolver::learn(const StorageGame& game, const StorageStart& start,
                                           const StorageCallbacks& callbacks) const {
  if (start.policy.probability.empty()) return mirror_descent(game, options_, callbacks);
  MirrorDescentOptions warm = options_;
  warm.initial_policy = start.policy;
  return mirror_descent(game, warm, callbacks);
}

}  // namespace smg
