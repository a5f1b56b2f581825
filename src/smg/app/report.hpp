#pragma once
// smg report: which jobs a scenario calls for, and running them with the same calls as the
// commands (solve, price, learn), so the report's result files are the commands' files.
//   G2 applies (linear utility, liftable storage): the equilibrium by the potential maximiser,
//     FIP for its convergence figure (up to fip_max_users users), and demand response against
//     a flat tariff (the scenario's [baseline] flat_price, else the revenue-neutral one;
//     leader/flat_tariff.hpp);
//   storage or a utility table: FP + MDP on the storage game G1 as `smg learn` runs it;
//   with [pricing.grid] and [leader]: the pricing grid as `smg price` searches it (against G2
//     where it applies, else G1), and on G1 with batteries the same grid for the same users
//     without them (`smg price --without-storage`): the value of storage to the leader.
// The demand-response indicators (leader/indicators.hpp) of every tariff solved.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "smg/app/learn.hpp"
#include "smg/app/price.hpp"
#include "smg/app/progress.hpp"
#include "smg/app/solve.hpp"
#include "smg/app/tariff_comparison.hpp"
#include "smg/leader/flat_tariff.hpp"
#include "smg/leader/indicators.hpp"

namespace smg::app {

struct ReportSettings {
  std::optional<std::uint64_t> seed;  ///< FIP's start and FP's episodes; default the scenario's [solver] seed
  std::size_t fip_max_users = 500;    ///< FIP (O(n) iterations of O(n·T·L)) only up to this many users
  std::int64_t learn_iterations = LearnSettings{}.iterations;  ///< FP + MDP iterations (≥ 1), learn's default
  /// The stage game of the θ-against-demand figure: stage (1-based) and error level ω;
  /// default stage 1 at the level nearest 0.
  std::optional<int> theta_stage;
  std::optional<double> theta_omega;
  /// Users (1-based) the learning panels follow; unset: learn's default (LearnSettings).
  std::optional<std::vector<std::size_t>> track_users;
  bool pdf = false;  ///< the figures also as PDF (always PNG and SVG)
  /// Price the users without their batteries too, where the storage game is priced and some
  /// user has one (default true).
  bool storage_comparison = true;
  /// The blocks of the best time-of-use tariff the report compares (PriceSettings::compare_blocks,
  /// "1-7,8-17,18-24"); unset: the scenario's own blocks under rule = "time-of-use", else the
  /// horizon cut in three. Only where the report draws that tariff (G2 with [leader] costs).
  std::optional<std::string> compare_blocks;

  /// Throws SettingsError naming the field.
  void validate() const;
};

/// The options of smg report (app/option_table.hpp) but the figure's stage game, the tracked
/// users and the two switches (pdf, storage_comparison).
const OptionTable<ReportSettings>& report_options();

struct ReportPlan {
  std::string g2_refusal;  ///< why G2 does not apply ("" if it does)
  bool g2 = false, fip = false, pricing = false, learn = false;
  bool storage_comparison = false;   ///< pricing without the batteries as well
  bool theta_figure = false;         ///< G2 applies (its per-user demands are written)
  int theta_t = 0, theta_level = 0;  ///< 0-based stage game of the θ figure
  std::uint64_t seed = 1;
  std::size_t users = 0;
  std::size_t fip_max_users = 0;
};

/// Throws SettingsError (e.g. a θ stage that is not one of the scenario's).
ReportPlan plan_report(const Scenario& scenario, const ReportSettings& settings = {});

/// Demand response of the G2 equilibrium against a flat tariff.
struct DemandResponse {
  double flat_price = 0;
  bool flat_price_given = false;  ///< [baseline] flat_price; else revenue-neutral
  FlatTariffResponse flat;
  /// The users' total demand under a flat price p at each of `curve_prices`, from 0 to 1.1 ×
  /// the largest of θ, p̄ and the prices of stage games with demand: their demand curve.
  std::vector<double> curve_prices, curve_demand;
};


struct ReportResults {
  ReportPlan plan;
  std::optional<SolveResult> equilibrium;              ///< solve() with the potential maximiser
  std::optional<SolveResult> fip;                      ///< solve() with FIP
  std::optional<PriceResult> pricing;                  ///< price() on the scenario's grid (G2: potential maximiser)
  /// G2, study rule, up to 10^5 users: the per-stage rule at its exact optimum over the grid's box.
  std::optional<TariffIndicators> per_stage_best;
  /// G2 with leader costs (priced or not): the time-of-use tariff at its exact optimum on the settings'
  /// compare_blocks, else the default blocks (the scenario's own under rule = "time-of-use";
  /// app/tariff_comparison.hpp).
  std::optional<TariffIndicators> time_of_use_best;
  std::optional<PriceResult> pricing_without_storage;  ///< the same without the batteries
  std::optional<LearnResult> learning;                 ///< learn() with learn_iterations and the seed
  std::optional<DemandResponse> demand_response;       ///< with the equilibrium, unless refused
  std::string demand_response_refusal;                 ///< why there is none despite an equilibrium
  /// rtp (the equilibrium at the scenario's prices), rtp_best (at the grid's best prices),
  /// flat (the baseline), learned (FP + MDP's final policy), learned_best (the storage game's
  /// policy at the grid's best prices), learned_best_without_storage (at the best prices
  /// without batteries), those that were run.
  std::vector<TariffIndicators> indicators;
};

ReportResults run_report(const Scenario& scenario, const ReportSettings& settings = {},
                         const ProgressCallback& progress = {});

}  // namespace smg::app
