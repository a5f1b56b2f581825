#pragma once
// What every learning algorithm of the storage game G1 shares (STYLE.md "Seams for what comes
// next"; OpenSpiel's CFRSolverBase and Ceres' LinearSolver::Create are the models): a solver
// learns a profile from a start (cold, or warm from an earlier run), records checkpoints with
// their NashConv, and hands back a StorageLearning that evaluation, NashConv, the writers and
// Python use without knowing which solver made it. Fictitious play with MDP best responses
// (fictitious_play.hpp) is the one solver today; a solver is chosen by StorageAlgorithm
// (storage_solver.hpp creates it from options).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "smg/storage_game/information_relaxation.hpp"
#include "smg/storage_game/nash_conv.hpp"
#include "smg/storage_game/storage_game.hpp"
#include "smg/util/enum_table.hpp"

namespace smg {

/// The storage game's learning algorithms.
enum class StorageAlgorithm {
  FictitiousPlay,  ///< "fp": fictitious play with MDP best responses (docs/model.md 4.6), the default
  MirrorDescent,   ///< "omd": online mirror descent on the MDPs' Q-values (mirror_descent.hpp)
  NoRegret,        ///< "cce": regret matching on the MDPs' Q-values, certified by the CCE gap (no_regret.hpp)
};
inline constexpr EnumTable<StorageAlgorithm, 3> kStorageAlgorithms{{{{StorageAlgorithm::FictitiousPlay, "fp"},
                                                                     {StorageAlgorithm::MirrorDescent, "omd"},
                                                                     {StorageAlgorithm::NoRegret, "cce"}}}};

/// What a run's checkpoints certify: NashConv of its policy (fp, omd), or the CCE gap of its
/// empirical distribution of joint play (cce).
inline constexpr const char* kNashConvCertificate = "NashConv";
inline constexpr const char* kCceGapCertificate = "CCE gap";

/// A state (t, l, b) of one class whose action probabilities are recorded.
struct TrackedState {
  std::size_t class_index = 0;
  int t = 0, level = 0, b = 0;
};

struct NashConvPoint {
  std::int64_t iteration = 0;
  double sum_over_users = 0;  ///< NashConvResult::sum_over_users
  double mean_per_user = 0;   ///< NashConvResult::mean_per_user
  std::string method;         ///< NashConvResult::method_name()
  bool certificate = false;
};

/// The CCE gap (cce_gap.hpp) of the empirical distribution of joint play at a checkpoint.
struct CceGapPoint {
  std::int64_t iteration = 0;
  double sum_over_users = 0;  ///< CceGapResult::sum_over_users
  double mean_per_user = 0;   ///< CceGapResult::mean_per_user
  double max_per_user = 0;    ///< CceGapResult::max_per_user
  std::string method;         ///< CceGapResult::method_name()
  bool certificate = false;
};

/// Probabilities of every feasible action at one tracked state, one row per checkpoint.
struct ActionTrace {
  TrackedState state;
  std::vector<StorageAction> actions;
  std::vector<std::vector<double>> probabilities;  ///< [checkpoint][action]
};

/// The result of a learning run, whichever solver made it.
/// The first classes whose values and policy the tables print (results/storage_files.hpp): a
/// sharded learning keeps their policy on rank 0 (StorageLearning::sharded).
constexpr std::size_t kLearningTableClasses = 10;

struct StorageLearning {
  StorageAlgorithm algorithm = StorageAlgorithm::FictitiousPlay;
  std::string solver = "FP+MDP";    ///< the solver's name, as results print it
  std::string variant;              ///< the solver's variant, e.g. "sampled" or "expected" for FP+MDP
  std::int64_t iterations = 0;      ///< run: K, or fewer when stopped at the NashConv tolerance
  bool converged = false;           ///< stopped at the NashConv tolerance
  bool time_limit_reached = false;  ///< stopped at the first checkpoint after the time limit
  Policy policy;                    ///< the learned profile (FP+MDP: the average π^{K+1})
  /// The solver's state beside the policy that a warm start of the same solver resumes from
  /// (FP+MDP: the beliefs m_i(t, e), class-major classes·T·L); empty if it has none.
  std::vector<double> beliefs;
  std::vector<std::int64_t> checkpoints;
  std::string schedule;                 ///< "every iteration", "every 10 iterations", "log-spaced"
  std::vector<NashConvPoint> nashconv;  ///< one per checkpoint (if computed); empty for "CCE gap"
  /// What the checkpoints certify: kNashConvCertificate (`nashconv`) or kCceGapCertificate (`cce_gap`).
  std::string certificate = kNashConvCertificate;
  std::vector<CceGapPoint> cce_gap;  ///< one per checkpoint (if computed) when the certificate is the CCE gap
  /// The information-relaxation bound on the final mixture's CCE gap, when asked
  /// (NoRegretOptions::cce_gap_bound; its `bounds` is "CCE gap").
  std::optional<RelaxationBound> cce_gap_bound;
  std::vector<ActionTrace> traces;
  /// A run of several processes with the solver's `shard` option (FictitiousPlayOptions::shard):
  /// `policy` and `beliefs` are only this process's classes [first_class, last_class) (its part
  /// of class_shards.hpp, StorageGame::window), laid out as that window's. False (default):
  /// every class. After app::learn, rank 0's `policy` also holds the first kLearningTableClasses
  /// classes when its own are fewer (the tables print them), and the outputs read the others'
  /// from their processes (storage_game/policy_blocks.hpp).
  bool sharded = false;
  std::size_t first_class = 0, last_class = 0;
  double seconds = 0;           ///< total
  double nashconv_seconds = 0;  ///< of which NashConv (or the CCE gap)
  /// One line: solver, variant, iterations, final NashConv (or CCE gap) and its method.
  std::string brief_report() const;
};

/// Where a run starts. Empty (default): the solver's cold start (FP+MDP: uniform policy,
/// midpoint beliefs). Else a warm start, e.g. from the equilibrium at neighbouring prices: the
/// policy and the solver state of an earlier run on a game of the same shape, stepping as if
/// `step_offset` iterations had been run.
struct StorageStart {
  Policy policy;
  std::vector<double> beliefs;
  std::int64_t step_offset = 0;

  bool cold() const { return policy.probability.empty() && beliefs.empty(); }
  /// Resumes from `learned`.
  static StorageStart from(const StorageLearning& learned, std::int64_t step_offset = 0) {
    return {learned.policy, learned.beliefs, step_offset};
  }
};

/// A long run's journal (issue 24: long runs keep their work; learning_journal.hpp): its state
/// after a checkpoint packed into bytes (util/packet.hpp: iteration k, the learning so far, the
/// solver's own state), and a saved state to resume from. A resumed run ends with the bytes of
/// one never stopped. One process only: a run of several neither saves nor resumes (each
/// process holds its own classes).
struct StorageJournal {
  /// Called after a checkpoint that is not the run's last with the run's state, when the time
  /// since the last call is at least ten times what that call took (util/save_throttle.hpp), so
  /// that saving costs at most about a tenth of the run. Default: none.
  std::function<void(std::span<const std::byte> state, std::int64_t iteration, std::int64_t iterations)> save;
  /// A state `save` was given by a run of the same solver, options and game: the run continues
  /// after its checkpoint. Empty (default): from the start.
  std::vector<std::byte> resume;
};

/// What a run reports while it learns; any may be empty.
struct StorageCallbacks {
  std::function<void(std::size_t done, std::size_t total)> progress;  ///< after every iteration
  std::function<void(const NashConvPoint&)> checkpoint;               ///< after every checkpoint's NashConv
  /// The run's journal (the caller's, alive for the run); null (default): none.
  const StorageJournal* journal = nullptr;
};

/// A learning algorithm for the storage game, configured by its options when created.
class StorageSolver {
 public:
  virtual ~StorageSolver() = default;
  virtual StorageAlgorithm algorithm() const = 0;
  /// How many checkpoints a run on `game` records (without allocating them), for memory
  /// estimates and trace budgets.
  virtual std::int64_t checkpoint_count(const StorageGame& game) const = 0;
  /// Learns on `game` from `start`. Throws SettingsError naming the option on bad options (or a
  /// start that does not fit the game), smg::Error when the run would not fit in memory.
  virtual StorageLearning learn(const StorageGame& game, const StorageStart& start = {},
                                const StorageCallbacks& callbacks = {}) const = 0;
};

/// A schedule's k with −1 (automatic) resolved: every iteration when the path tree has at most
/// 10^4 nodes, else log-spaced (0); other values as given.
std::int64_t resolved_checkpoint_every(const StorageGame& game, std::int64_t every);
/// The states traced when none are asked: classes 1..min(classes, 8), every stage t, the
/// likeliest level at t, every storage level b.
std::vector<TrackedState> default_tracked_states(const StorageGame& game);
/// Throws Error("tracked") for a traced state that is not a state of `game`.
void require_tracked_states(const StorageGame& game, const std::vector<TrackedState>& tracked);

/// A checkpoint of a run at iteration k: the traced states' probabilities under
/// `learning.policy` and, if `nashconv`, its NashConv (reported to `callbacks.checkpoint`).
/// True when that NashConv reaches `tolerance` (then `learning.converged` is set).
bool record_checkpoint(const StorageGame& game, std::int64_t k, const std::optional<NashConvOptions>& nashconv,
                       const std::optional<double>& tolerance, const StorageCallbacks& callbacks,
                       StorageLearning& learning);

/// The start every solver shares: `learning`'s iterations K, its checkpoint schedule and the
/// checkpoints' iterations (`every` resolved, learning_checkpoints), and an empty trace of
/// each tracked state with its actions.
void start_learning(const StorageGame& game, std::int64_t iterations, std::int64_t every,
                    const std::vector<TrackedState>& tracked, StorageLearning& learning);

/// The checks of a start that every solver shares: the tracked states are states of `game`
/// (Error "tracked"), and a warm start's policy has the game's shape (SettingsError "initial_policy").
void require_start_shape(const StorageGame& game, const std::vector<TrackedState>& tracked,
                         const Policy& initial_policy);

/// A tolerance the run stops at (`option`): a finite number > 0, and given only when
/// `certificate` ("NashConv", "the CCE gap") is computed at the checkpoints (`computed`).
void require_stopping_tolerance(const char* option, const std::optional<double>& tolerance, bool computed,
                                const char* certificate);

class DemandExchange;  // demand_exchange.hpp

/// The beliefs of the classes [first, last) of `game` (a whole game or a process's window of one:
/// its classes are then the whole game's from class_offset() on) from their members' expected demands
/// own[i·S + s] = E[d_i; e^t = e] (S = T·L stage games): the classes' sums
/// (contribution[i·S + s] = weight_i·own) totalled over all classes by `exchange`, then
/// beliefs[i·S + s] = m_i(t, e) = E[D_−i^t | e^t = e] = (total − own)/Pr(e^t = e), 0 where the
/// stage game is never reached (`reach`). `contribution` and `totals` are the caller's buffers.
void others_expected_demand(const StorageGame& game, std::size_t first, std::size_t last,
                            const std::vector<double>& own, const std::vector<double>& reach,
                            DemandExchange& exchange, std::vector<double>& contribution, std::vector<double>& totals,
                            std::vector<double>& beliefs);

struct ClassShards;  // class_shards.hpp

/// A checkpoint of a run whose processes each hold only their classes (`learning.sharded`, the
/// window `window` of the game per process, cut by `shards`): the traced states' probabilities
/// from the processes holding them, NashConv (Markov MDP) by the processes together on their
/// windows (nash_conv). Collective; as record_checkpoint otherwise.
bool record_sharded_checkpoint(const ClassShards& shards, const StorageGame& window,
                               std::int64_t k, const std::optional<NashConvOptions>& nashconv,
                               const std::optional<double>& tolerance, const StorageCallbacks& callbacks,
                               StorageLearning& learning);

/// The window of `game` a process holds in a run of several (class_shards.hpp): its part of
/// `shards`, or the whole game (a copy) in a run of one.
StorageGame process_window(const StorageGame& game, const ClassShards& shards);

/// Before record_checkpoint in a run of several processes, whose processes each hold their
/// classes (class_shards.hpp): the whole policy when NashConv reads it, else only the traced
/// states' probabilities (a few numbers, not the policy). Nothing with one process.
void share_checkpoint_policy(const StorageGame& game, const ClassShards& shards, bool nashconv,
                             StorageLearning& learning);

/// The checkpoints of a schedule for K iterations, ascending: k > 0 every k iterations, 0
/// log-spaced (1..10, 20..100, 200..); iteration 0 and K always included.
std::vector<std::int64_t> learning_checkpoints(std::int64_t iterations, std::int64_t every);
/// Their number, without allocating them.
std::int64_t learning_checkpoint_count(std::int64_t iterations, std::int64_t every);
/// What a refusal of too many checkpoints advises (the memory budget, key `iterations`).
inline constexpr const char* kCheckpointMemoryAdvice =
    "reduce `iterations`, or record fewer checkpoints (`checkpoint_every` k > 1, or 0 for log-spaced)";

}  // namespace smg
