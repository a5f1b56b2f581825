#include "smg/leader/storage_pricing.hpp"

#include <chrono>

#include "smg/leader/pricing_search.hpp"
#include "smg/util/error.hpp"
#include "smg/util/parallel_for.hpp"

namespace smg {
namespace {

StoragePricingPoint summarise(const StorageEquilibrium& eq, std::optional<std::size_t> warm_from) {
  const NashConvPoint& nc = eq.learning.nashconv.back();
  StoragePricingPoint p;
  p.alpha = eq.pricing.alpha;
  p.beta = eq.pricing.beta;
  p.leader_payoff = eq.leader_payoff();
  p.leader_standard_error = eq.evaluation.leader_standard_error;
  p.exact = eq.evaluation.exact;
  p.evaluation = to_string(eq.evaluation.method);
  p.nashconv_mean = nc.mean_per_user;
  p.nashconv_sum = nc.sum_over_users;
  p.nashconv_method = nc.method;
  p.certificate = nc.certificate;
  p.iterations = eq.learning.iterations;
  p.converged = eq.learning.converged;
  p.warm_start_from = warm_from;
  return p;
}

/// Is grid point a better than b (higher U; ties to the first in grid order)?
bool better(const std::vector<StoragePricingPoint>& grid, std::size_t a, std::size_t b) {
  return grid[a].leader_payoff > grid[b].leader_payoff || (grid[a].leader_payoff == grid[b].leader_payoff && a < b);
}

}  // namespace

std::size_t StoragePricingResult::unconverged() const {
  std::size_t count = 0;
  for (const StoragePricingPoint& p : grid) count += p.converged ? 0 : 1;
  return count;
}

StorageGame storage_game_at(const Scenario& scenario, const PricingRule& pricing) {
  Scenario at = scenario;
  at.pricing = pricing;
  return StorageGame(at);
}

StorageEquilibrium solve_storage_equilibrium(const Scenario& scenario, const PricingRule& pricing,
                                             const StoragePricingOptions& options, const StorageLearning* warm) {
  if (!scenario.leader)
    throw Error("leader", "is missing; pricing needs the leader's costs ([leader] unit_cost, penalty, target)");
  SMG_CHECK(options.learning.nashconv_tolerance.has_value(), "the pricing search stops at a NashConv tolerance");
  if (options.algorithm == StorageAlgorithm::NoRegret)
    throw SettingsError("algorithm", "cce certifies the CCE gap, not NashConv; the pricing search needs fp or omd");
  const StorageGame game = storage_game_at(scenario, pricing);
  MirrorDescentOptions omd = options.mirror_descent;
  omd.nashconv_tolerance = options.learning.nashconv_tolerance;
  omd.nashconv_options = options.learning.nashconv_options;
  const std::unique_ptr<StorageSolver> solver = make_storage_solver({options.algorithm, options.learning, omd, {}});
  const StorageStart start = warm ? StorageStart::from(*warm, options.warm_step_offset) : StorageStart{};
  StorageEquilibrium eq{pricing, solver->learn(game, start), {}, {}};
  eq.evaluation = evaluate_profile(game, eq.learning.policy, options.evaluation);
  return eq;
}

StoragePricingResult search_storage_pricing(const Scenario& scenario, const PricingGrid& grid,
                                            const StoragePricingOptions& options,
                                            const StoragePricingProgress& progress) {
  const auto start = std::chrono::steady_clock::now();
  require_pricing_inputs(scenario, grid);
  if (!options.learning.nashconv_tolerance)
    throw SettingsError("nashconv_tolerance", "is needed: the pricing search stops each point at a NashConv tolerance");

  const std::size_t A = grid.alpha.size(), B = grid.beta.size(), points = A * B;
  StoragePricingResult r;
  r.options = options;
  r.options.learning.progress = {};
  r.grid.resize(points);
  std::size_t solved = 0;
  std::optional<std::size_t> best;
  auto rule_at = [&](std::size_t ia, std::size_t ib) {
    PricingRule rule = scenario.pricing;
    rule.alpha = grid.alpha[ia];
    rule.beta = grid.beta[ib];
    return rule;
  };
  // Records a solved point; keeps the best equilibrium (moved from `eq` when it is the best).
  auto record = [&](std::size_t index, StorageEquilibrium& eq, std::optional<std::size_t> from) {
    r.grid[index] = summarise(eq, from);
    r.iterations += eq.learning.iterations;
    ++solved;
    if (!best || better(r.grid, index, *best)) {
      best = index;
      r.best = eq;
    }
  };

  // The latest equilibrium of every α row: the warm start of its next point.
  std::vector<StorageEquilibrium> row(A);
  // Column 0, one point after the other: (0, 0) cold, then (i, 0) from (i − 1, 0).
  for (std::size_t ia = 0; ia < A; ++ia) {
    const bool warm = options.warm_start && ia > 0;
    row[ia] = solve_storage_equilibrium(scenario, rule_at(ia, 0), options, warm ? &row[ia - 1].learning : nullptr);
    record(ia * B, row[ia], warm ? std::optional<std::size_t>((ia - 1) * B) : std::nullopt);
    if (progress) progress(solved, points, r.grid[*best]);
  }
  // Then column by column, the rows in parallel: (i, j) from (i, j − 1).
  const auto rows = static_cast<std::int64_t>(A);
  for (std::size_t ib = 1; ib < B; ++ib) {
    parallel_for(0, rows, rows > 1, Schedule::Dynamic, [&](std::int64_t i) {
      const auto ia = static_cast<std::size_t>(i);
      const StorageEquilibrium* from = options.warm_start ? &row[ia] : nullptr;
      StorageEquilibrium eq =
          solve_storage_equilibrium(scenario, rule_at(ia, ib), options, from ? &from->learning : nullptr);
      row[ia] = std::move(eq);
    });
    for (std::size_t ia = 0; ia < A; ++ia)
      record(ia * B + ib, row[ia], options.warm_start ? std::optional<std::size_t>(ia * B + ib - 1) : std::nullopt);
    if (progress) progress(solved, points, r.grid[*best]);
  }
  SMG_CHECK_EQ(solved, points);
  r.best_index = *best;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace smg
