#pragma once
// The leader's pricing search against the storage game G1 (docs/model.md 4.7 with the lower level of
// docs/model.md 4.6; issue 8 §2): for every (α, β) of a grid (γ1, γ2 fixed) the users' equilibrium is
// learned by FP + MDP (or OMD) until its NashConv (mean per user) is at most a tolerance or an
// iteration cap is reached (with cce: by regret matching until the CCE gap of its empirical
// distribution of joint play is at most the tolerance; U is then the average policy's, as
// smg learn's `under_the_cce`), the learned policy is evaluated (U exact on the lattice or the
// path tree, else Monte Carlo with its standard error), and the best point is kept with its
// learned policy and NashConv as its certificate.
//
// Warm starts: a point starts from the policy and beliefs learned at a neighbouring point.
// The grid is walked as a tree of neighbours, (0, 0) cold, (i, 0) from (i − 1, 0) along the
// first β column, then (i, j) from (i, j − 1) along every α row, so that the rows of a column
// j are independent: they are solved in parallel (results do not depend on the number of
// threads), and with several processes the rows are dealt out to them (docs/parallel.md; nor
// on the number of processes). Cold starts solve every point from the uniform start of
// docs/model.md 4.6.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "smg/leader/tariff_constraints.hpp"
#include "smg/model/scenario.hpp"
#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/fictitious_play.hpp"
#include "smg/storage_game/nash_conv.hpp"
#include "smg/storage_game/no_regret.hpp"
#include "smg/storage_game/storage_solver.hpp"

namespace smg {

struct StoragePricingOptions {
  /// The storage game's solver at every point (default "fp"); `learning` holds its options.
  StorageAlgorithm algorithm = StorageAlgorithm::FictitiousPlay;
  /// FP + MDP at every point: `iterations` is the cap, `nashconv_tolerance` (required, > 0)
  /// the stopping rule; the warm-start fields are set per point. Defaults as
  /// FictitiousPlayOptions.
  FictitiousPlayOptions learning;
  /// OMD's options when `algorithm` is omd: its stopping rule and NashConv class are
  /// `learning`'s (nashconv_tolerance, nashconv_options), set at every point.
  MirrorDescentOptions mirror_descent;
  /// Regret matching's options when `algorithm` is cce: its stopping rule is `learning`'s
  /// nashconv_tolerance applied to the CCE gap (mean per user) of the point's mixture, and the
  /// CCE gap's class is `learning`'s nashconv_options, both set at every point. A warm start
  /// is the neighbour's average policy as π⁰ (regrets and the mixture start afresh).
  NoRegretOptions no_regret;
  /// How the learned policy is evaluated for U (default: lattice if exact, else path tree,
  /// else Monte Carlo with the same seed at every point, i.e. common random numbers).
  EvaluationOptions evaluation;
  /// Warm-start each point from its neighbour's policy and beliefs (default true).
  bool warm_start = true;
  /// A warm-started point's FP steps as if this many iterations had been run
  /// (FictitiousPlayOptions::step_offset; ≥ 0, default 0); cold points start at 0.
  std::int64_t warm_step_offset = 0;
  /// The tariff's constraints (leader/tariff_constraints.hpp), checked on every point's
  /// evaluation; the search keeps the best feasible point. None by default.
  TariffConstraints constraints;
  /// With bill_increase_max: each [[users]] group's bill under the flat tariff.
  std::vector<GroupBill> flat_bills;
};

/// One lower-level solve: the learned equilibrium at one price rule and its evaluation.
struct StorageEquilibrium {
  PricingRule pricing;
  StorageLearning learning;      ///< policy, beliefs, NashConv at the checkpoints
  ProfileEvaluation evaluation;  ///< U (exact or Monte Carlo), expected demand and price per stage
  /// The history-tree NashConv of the policy when its checkpoints' class is not a certificate
  /// (the Markov MDP) and the tree fits: set for the answer by app::price.
  std::optional<NashConvResult> tree_certificate;
  /// Each given constraint (StoragePricingOptions::constraints) at this tariff; empty without.
  std::vector<ConstraintCheck> checks;

  double leader_payoff() const { return evaluation.leader_payoff.value_or(0); }
  /// NashConv (mean per user) at the last checkpoint (fp, omd).
  double nashconv() const { return learning.nashconv.back().mean_per_user; }
  /// The CCE gap of the learned mixture at the last checkpoint (cce), else null.
  const CceGapPoint* cce_gap() const {
    return learning.certificate == kCceGapCertificate && !learning.cce_gap.empty() ? &learning.cce_gap.back() : nullptr;
  }
};

struct StoragePricingPoint {
  double alpha = 0, beta = 0;
  double leader_payoff = 0;                     ///< U (a Monte Carlo estimate unless `exact`)
  std::optional<double> leader_standard_error;  ///< Monte Carlo only
  bool exact = true;                            ///< U exact (lattice, path tree) or Monte Carlo
  std::string evaluation;                       ///< "lattice", "tree" or "montecarlo"
  double nashconv_mean = 0;                     ///< NashConv of the final policy, mean per user (NaN with cce)
  double nashconv_sum = 0;                      ///< and summed over the users (NaN with cce)
  std::string nashconv_method;                  ///< NashConvResult::method_name() (empty with cce)
  bool certificate = false;                     ///< the NashConv (cce: the CCE gap) bounds every PMS deviation
  /// Algorithm cce: the CCE gap of the point's learned mixture (its certificate); unset for fp and omd.
  std::optional<CceGapPoint> cce_gap;
  std::int64_t iterations = 0;                  ///< iterations run at this point
  bool converged = false;                       ///< NashConv (cce: CCE gap) ≤ tolerance within the cap
  std::optional<std::size_t> warm_start_from;   ///< grid index of the neighbour it started from
  /// With constraints: whether every one holds at the point (unset without), and each one there.
  std::optional<bool> feasible;
  std::vector<ConstraintCheck> checks;
};

class PacketWriter;
class PacketReader;
/// A grid point's summary as bytes (util/packet.hpp): for the other processes, the journal and pickles.
void pack(PacketWriter& out, const StoragePricingPoint& p);
void unpack(PacketReader& in, StoragePricingPoint& p);

struct StoragePricingResult {
  std::vector<StoragePricingPoint> grid;  ///< α-major: index = ia·|β| + ib
  std::size_t best_index = 0;             ///< highest (estimated) U; ties to the first in grid order
  StorageEquilibrium best;                ///< the best point's equilibrium: its certificate
  StoragePricingOptions options;          ///< the options used
  std::int64_t iterations = 0;            ///< FP iterations over all points
  double seconds = 0;
  /// With constraints (as the demand game's search): the best point is the best feasible one;
  /// the best of all points, and the constraints it breaks (those that bind).
  std::optional<std::size_t> unconstrained_best_index;
  std::vector<std::string> binding;

  const StoragePricingPoint& best_point() const { return grid[best_index]; }
  /// Number of points whose NashConv is above the tolerance (the cap was reached first).
  std::size_t unconverged() const;
};

/// The storage game of `scenario` at prices `pricing` (a copy with (α, β, γ1, γ2) replaced).
StorageGame storage_game_at(const Scenario& scenario, const PricingRule& pricing);

/// Each of `options.constraints` on a tariff's evaluated policy of `game` (the scenario's storage
/// game at its prices): revenue and peak as evaluated, the price cap on E[P | t, e] at reachable
/// stage games, each [[users]] group's bill from its classes' (against `options.flat_bills`).
std::vector<ConstraintCheck> storage_constraint_checks(const Scenario& scenario, const StorageGame& game,
                                                       const ProfileEvaluation& evaluation,
                                                       const StoragePricingOptions& options);

/// FP + MDP at `pricing`, cold or warm-started from `warm` (its policy and beliefs), then the
/// evaluation and, with constraints, their checks. Throws SettingsError on bad options, smg::Error if the scenario has no leader
/// costs or its storage game is not valid.
StorageEquilibrium solve_storage_equilibrium(const Scenario& scenario, const PricingRule& pricing,
                                             const StoragePricingOptions& options,
                                             const StorageLearning* warm = nullptr);

/// Called after each grid point (or column of points solved in parallel) with (points done,
/// points in all, the best point so far), from the caller's thread.
using StoragePricingProgress = std::function<void(std::size_t, std::size_t, const StoragePricingPoint&)>;

/// A long search's journal (issue 24: long runs keep their work): its state after a step (a
/// point of column 0, or a whole later column) packed into bytes (util/packet.hpp: the points
/// so far, each row's warm start, the best equilibrium), and a saved state to resume from. A
/// resumed search ends with the bytes of one never stopped. One process only: a run of
/// several neither saves nor resumes (its rows' states are apart).
struct StoragePricingJournal {
  /// Called from the search's thread after a step with its state, when the time since the last
  /// call is at least ten times what that call took (so that saving costs at most about a
  /// tenth of the run); the last step is not saved (the search is then over). Default: none.
  std::function<void(std::span<const std::byte> state, std::size_t done, std::size_t points)> save;
  /// A state `save` was given: the search continues after its step. Empty (default): from the start.
  std::vector<std::byte> resume;
};

/// Throws smg::Error if the scenario has no leader costs or a grid axis is empty,
/// SettingsError on bad options, Error("resume") when `journal.resume` is not a state of this
/// grid and options. An exception of a point (or of `progress`, or `journal.save`) stops the search.
StoragePricingResult search_storage_pricing(const Scenario& scenario, const PricingGrid& grid,
                                            const StoragePricingOptions& options,
                                            const StoragePricingProgress& progress = {},
                                            const StoragePricingJournal& journal = {});

}  // namespace smg
