#pragma once
// Estimating the renewable chain from a replicate matrix ζ[r][t] (docs/model.md 5.2, the source
// study's procedure): forecast ê^t = mean over r of ζ[r][t]; each deviation ζ[r][t] − ê^t is
// mapped to the nearest error level; q̂(ω'|ω) = (pairs of consecutive stages going ω → ω') /
// (pairs leaving ω), pooled over t or per t. A row with no pairs is an error unless add-λ
// smoothing is asked for: q̂(ω'|ω) = (count + λ) / (row total + L·λ).

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "smg/renewables/renewable_chain.hpp"
#include "smg/renewables/replicate_matrix.hpp"

namespace smg {

struct ChainEstimationOptions {
  /// The error levels Ω, in the order the chain will use (rows and columns of q̂). Empty:
  /// choose `auto_levels` levels from the data.
  std::vector<double> levels;
  /// With no `levels`: K symmetric levels spaced by m = the mean absolute deviation over all
  /// ζ[r][t] − ê^t, highest first: K = 3 gives {+m, 0, −m}; odd K, {jm : j = (K−1)/2 … −(K−1)/2};
  /// even K, {(j − ½)m : j = K/2 … −K/2 + 1}. Default 3.
  int auto_levels = 3;
  /// If > 0, auto levels are multiples of this (m is rounded to the nearest one first). Default 0: none.
  double round_levels = 0;
  /// false (default): one matrix pooled over every step t → t+1; true: one matrix per step.
  bool per_stage = false;
  /// Add-λ smoothing (λ > 0); unset (default): a row without observations is an error.
  std::optional<double> smoothing;
  /// With no smoothing, a row without observations is an error (default), or, if this is set,
  /// filled with q̂(ω|ω) = 1 and reported in `filled_rows`. With per-stage matrices and
  /// `empirical_initial` such a level has probability 0 at that stage, so the fill changes no
  /// reach probability (the hourly layout: at night every deviation is 0).
  bool fill_empty_rows = false;
  /// false (default): each deviation goes to the nearest level. true: to the nearest level ω
  /// with ê^t + ω ≥ 0 (docs/model.md 2.1 needs every reachable e^t ≥ 0; with diurnal data a shared
  /// level −m is below a small dawn forecast).
  bool nonnegative_energy = false;
  /// false (default): p¹ uniform (the source study); true: the frequencies of the levels at
  /// stage 1 (with the same smoothing if given).
  bool empirical_initial = false;
};

/// The estimate with its evidence.
struct ChainEstimate {
  std::vector<double> forecast;                        ///< ê^t, per stage
  std::vector<double> levels;                          ///< Ω, in matrix order
  bool auto_levels = false;                            ///< chosen from the data?
  double mean_absolute_deviation = 0;                  ///< m over every ζ[r][t] − ê^t
  std::vector<std::vector<double>> deviations;         ///< ζ[r][t] − ê^t
  std::vector<std::vector<int>> level_index;           ///< the nearest level of each deviation
  std::vector<std::vector<std::vector<long>>> counts;  ///< [matrix][from][to]: 1 pooled, or T−1
  std::vector<Matrix> transition;                      ///< q̂, same shape as counts
  std::vector<long> initial_counts;                    ///< levels at stage 1
  std::vector<double> initial;                         ///< p¹
  std::optional<double> smoothing;
  bool per_stage = false;
  bool empirical_initial = false;
  bool nonnegative_energy = false;
  /// Rows without observations filled by q̂(ω|ω) = 1: (matrix index, level index).
  std::vector<std::pair<int, int>> filled_rows;
};

/// Throws smg::Error (keys "levels", "auto_levels", "smoothing", "transition") on bad options,
/// fewer than 2 stages, or a row without observations and no smoothing.
ChainEstimate estimate_chain(const ReplicateMatrix& zeta, const ChainEstimationOptions& options);

/// The chain the estimate describes (validated: rows sum to 1, reachable e^t ≥ 0).
RenewableChain to_renewable_chain(const ChainEstimate& estimate);

/// Index of the level nearest to `deviation`; a tie goes to the level nearer 0, then the higher one.
int nearest_level(const std::vector<double>& levels, double deviation);
/// The same among the levels ω with forecast + ω ≥ 0; −1 if there is none.
int nearest_nonnegative_level(const std::vector<double>& levels, double deviation, double forecast);

}  // namespace smg
