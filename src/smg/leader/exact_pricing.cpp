#include "smg/leader/exact_pricing.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <queue>
#include <unordered_map>

#include "smg/leader/leader_payoff.hpp"
#include "smg/util/error.hpp"
#include "smg/util/parallel_for.hpp"

namespace smg {
namespace {

/// One stage game of a 2-D problem: a = α/denom_a, b = β/denom_b (PricingRule::coefficients'
/// arithmetic), its reach probability and renewable energy.
struct Game {
  double denom_a = 1, denom_b = 1, reach = 0, e = 0;
  StageCoefficients at(double alpha, double beta) const { return {alpha / denom_a, beta / denom_b}; }
};

/// The totals D*_s of a problem's stage games at one point, and U there (its part).
struct Corner {
  std::vector<std::int64_t> totals;
  double payoff = 0;
};

struct Box {
  double a1, a2, b1, b2;  // [α1, α2] × [β1, β2]
  double upper;           // the bound of U on the box
};
struct ByUpper {
  bool operator()(const Box& x, const Box& y) const { return x.upper < y.upper; }
};

struct PointHash {
  std::size_t operator()(const std::pair<double, double>& p) const {
    return std::hash<double>{}(p.first) * 1000003u ^ std::hash<double>{}(p.second);
  }
};

/// One 2-D branch and bound over the games of one problem.
class Problem {
 public:
  Problem(const PotentialMaximiser& maximiser, const LeaderCosts& costs, std::vector<Game> games,
          const ExactPricingOptions& options)
      : maximiser_(maximiser), costs_(costs), games_(std::move(games)), options_(options) {}

  ExactStageOptimum solve() {
    ExactStageOptimum out;
    const ExactPricingOptions& o = options_;
    Box root{o.alpha_low, o.alpha_high, o.beta_low, o.beta_high, 0};
    best_ = {o.alpha_high, o.beta_high, -std::numeric_limits<double>::infinity()};
    std::priority_queue<Box, std::vector<Box>, ByUpper> open;
    double closed_upper = -std::numeric_limits<double>::infinity();  // pruned or unsplittable boxes
    auto consider = [&](Box box) {
      ++boxes_;
      if (!evaluate(box)) {  // exact: U is linear increasing on the box, its maximum a corner value
        closed_upper = std::max(closed_upper, box.upper);
        return;
      }
      if (box.upper <= best_.payoff + tolerance())
        closed_upper = std::max(closed_upper, box.upper);
      else
        open.push(box);
    };
    consider(root);
    while (!open.empty() && open.top().upper > best_.payoff + tolerance()) {
      if (boxes_ >= o.max_boxes) break;
      const Box box = open.top();
      open.pop();
      // Split the side longer relative to the box of prices (a fixed parameter never).
      const double wa = o.alpha_high > o.alpha_low ? (box.a2 - box.a1) / (o.alpha_high - o.alpha_low) : 0;
      const double wb = o.beta_high > o.beta_low ? (box.b2 - box.b1) / (o.beta_high - o.beta_low) : 0;
      const bool split_alpha = wa >= wb;
      const double lo = split_alpha ? box.a1 : box.b1, hi = split_alpha ? box.a2 : box.b2;
      const double mid = lo + (hi - lo) / 2;
      if (!(mid > lo && mid < hi)) {  // adjacent doubles: nothing left to split
        closed_upper = std::max(closed_upper, box.upper);
        continue;
      }
      Box left = box, right = box;
      (split_alpha ? left.a2 : left.b2) = mid;
      (split_alpha ? right.a1 : right.b1) = mid;
      consider(left);
      consider(right);
    }
    out.alpha = best_.alpha;
    out.beta = best_.beta;
    out.leader_payoff = best_.payoff;
    out.upper_bound = std::max({best_.payoff, closed_upper, open.empty() ? closed_upper : open.top().upper});
    out.converged = out.upper_bound - best_.payoff <= tolerance();
    const double rounding = 1e-12 * std::max(1.0, std::abs(best_.payoff));
    out.attained = out.upper_bound - best_.payoff <= rounding;
    out.boxes = boxes_;
    out.corner_solves = static_cast<std::int64_t>(cache_.size() * games_.size());
    return out;
  }

 private:
  struct Best {
    double alpha, beta, payoff;
  };

  double tolerance() const { return options_.tolerance * std::max(1.0, std::abs(best_.payoff)); }

  double stage_term(const Game& g, StageCoefficients c, std::int64_t total) const {
    const auto d = static_cast<double>(total);
    return g.reach * stage_leader_payoff(costs_, c.a * d + c.b, d, g.e);
  }

  /// The totals and U at (α, β), solved once (the corners of neighbouring boxes are shared).
  const Corner& corner(double alpha, double beta) {
    auto [it, inserted] = cache_.try_emplace({alpha, beta});
    Corner& c = it->second;
    if (!inserted) return c;
    c.totals.resize(games_.size());
    for (std::size_t s = 0; s < games_.size(); ++s) {
      const StageCoefficients k = games_[s].at(alpha, beta);
      c.totals[s] = maximiser_.total(k);
      c.payoff += stage_term(games_[s], k, c.totals[s]);
    }
    if (c.payoff > best_.payoff) best_ = {alpha, beta, c.payoff};
    return c;
  }

  /// Sets box.upper; false if the box is exact (every D*_s constant on it).
  bool evaluate(Box& box) {
    // References into the cache stay valid as it grows (unordered_map's nodes do not move).
    const Corner& high = corner(box.a2, box.b2);  // the prices' upper-right corner: the least totals
    const Corner& low = corner(box.a1, box.b1);   // lower-left: the largest totals
    bool exact = true;
    double upper = 0;
    for (std::size_t s = 0; s < games_.size(); ++s) {
      const Game& g = games_[s];
      const std::int64_t d_lo = high.totals[s], d_hi = low.totals[s];
      SMG_CHECK(d_lo <= d_hi, "stage game {}: D* = {} at the upper corner above {} at the lower", s, d_lo, d_hi);
      const StageCoefficients k = g.at(box.a2, box.b2);
      if (d_lo == d_hi) {
        upper += stage_term(g, k, d_lo);
        continue;
      }
      exact = false;
      // The stage term at (α2, β2) is (a − k/2)·D² + (b − C + k·(e + r0))·D + const in D: its
      // largest value over the integers of [d_lo, d_hi] is at an end or beside the vertex.
      double best = std::max(stage_term(g, k, d_lo), stage_term(g, k, d_hi));
      const double curvature = k.a - 0.5 * costs_.penalty;
      if (curvature < 0) {
        const double vertex =
            -(k.b - costs_.unit_cost + costs_.penalty * (g.e + costs_.target)) / (2 * curvature);
        for (double v : {std::floor(vertex), std::ceil(vertex)})
          if (v > static_cast<double>(d_lo) && v < static_cast<double>(d_hi))
            best = std::max(best, stage_term(g, k, static_cast<std::int64_t>(v)));
      }
      upper += best;
    }
    box.upper = exact ? high.payoff : upper;
    return !exact;
  }

  const PotentialMaximiser& maximiser_;
  const LeaderCosts& costs_;
  std::vector<Game> games_;
  const ExactPricingOptions& options_;
  std::unordered_map<std::pair<double, double>, Corner, PointHash> cache_;
  Best best_{0, 0, 0};
  std::int64_t boxes_ = 0;
};

void require_bounds(double low, double high, const char* field) {
  if (!(std::isfinite(low) && std::isfinite(high) && low > 0 && high > 0))
    throw SettingsError(field, fmt::format("{}:{} is not allowed; bounds must be finite and > 0", low, high));
  if (low > high)
    throw SettingsError(field, fmt::format("{}:{} is inverted (low > high); give low:high with low <= high", low, high));
}

}  // namespace

void validate_exact_pricing(const ExactPricingOptions& o) {
  require_bounds(o.alpha_low, o.alpha_high, "exact_alpha_bounds");
  require_bounds(o.beta_low, o.beta_high, "exact_beta_bounds");
  if (!(std::isfinite(o.tolerance) && o.tolerance > 0))
    throw SettingsError("exact_tolerance", fmt::format("value {} is not allowed, must be a finite number > 0",
                                                        o.tolerance));
  if (o.max_boxes < 1)
    throw SettingsError("exact_max_boxes", fmt::format("value {} is not allowed, must be at least 1", o.max_boxes));
}

ExactPricingResult search_exact_pricing(const Scenario& scenario, const DemandGameSolver& solver,
                                        const ExactPricingOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  validate_exact_pricing(options);
  if (!scenario.leader)
    throw Error("leader",
                "is missing; the exact pricing search needs the leader's costs ([leader] unit_cost, penalty, target)");
  const PricingRule& rule = scenario.pricing;
  const bool per_stage = rule.family == PriceRuleFamily::PerStage;
  if (!per_stage && rule.family != PriceRuleFamily::Study)
    throw Error("pricing.rule", fmt::format("is \"{}\"; the exact search covers the study and per-stage rules only",
                                            kPriceRuleFamilies.name(rule.family)));
  const RenewableChain& chain = scenario.chain;
  const std::size_t n = scenario.users.size();
  const std::vector<double>& reach = solver.reach_probabilities();

  // The rule at a point: every α_t, β_t the same for per-stage (each stage's own below).
  auto rule_at = [&](double alpha, double beta) {
    PricingRule r = rule;
    r.alpha = alpha;
    r.beta = beta;
    if (per_stage) {
      r.stage_alpha.assign(static_cast<std::size_t>(chain.stages()), alpha);
      r.stage_beta.assign(static_cast<std::size_t>(chain.stages()), beta);
    }
    return r;
  };
  // The payoff range and the rule's checks at both extreme corners, before any search.
  DemandGameOptions totals;
  totals.profiles = false;
  solver.solve(rule_at(options.alpha_low, options.beta_low), totals);
  solver.solve(rule_at(options.alpha_high, options.beta_high), totals);

  ExactPricingResult result;
  result.options = options;
  result.best = rule_at(options.alpha_high, options.beta_high);
  auto games_of_stage = [&](int t) {
    std::vector<Game> games;
    for (int l = 0; l < chain.levels(); ++l) {
      const int s = t * chain.levels() + l;
      if (!(reach[s] > 0)) continue;  // a stage game never reached adds nothing to U
      const double e = chain.energy(t, l);
      games.push_back({static_cast<double>(n) * e + rule.gamma1_at(t), e + rule.gamma2_at(t), reach[s], e});
    }
    return games;
  };
  auto run = [&](std::vector<Game> games, int stage) {
    Problem problem(solver.maximiser(), *scenario.leader, std::move(games), options);
    ExactStageOptimum o = problem.solve();
    o.stage = stage;
    return o;
  };
  if (per_stage) {
    // The stages' problems are independent: in parallel, each deterministic, in stage order.
    result.problems.resize(static_cast<std::size_t>(chain.stages()));
    parallel_for(0, chain.stages(), chain.stages() > 1, Schedule::Dynamic, [&](std::int64_t t) {
      result.problems[static_cast<std::size_t>(t)] = run(games_of_stage(static_cast<int>(t)), static_cast<int>(t));
    });
    for (const ExactStageOptimum& o : result.problems) {
      result.best.stage_alpha[static_cast<std::size_t>(o.stage)] = o.alpha;
      result.best.stage_beta[static_cast<std::size_t>(o.stage)] = o.beta;
    }
  } else {
    std::vector<Game> games;
    for (int t = 0; t < chain.stages(); ++t)
      for (const Game& g : games_of_stage(t)) games.push_back(g);
    result.problems.push_back(run(std::move(games), -1));
    result.best.alpha = result.problems[0].alpha;
    result.best.beta = result.problems[0].beta;
  }
  for (const ExactStageOptimum& o : result.problems) {
    result.boxes += o.boxes;
    result.supremum += o.upper_bound;
  }
  result.attained = std::all_of(result.problems.begin(), result.problems.end(),
                                [](const ExactStageOptimum& o) { return o.attained; });
  result.converged = std::all_of(result.problems.begin(), result.problems.end(),
                                 [](const ExactStageOptimum& o) { return o.converged; });
  DemandGameOptions certify;
  certify.profiles = true;
  result.best_solution = solver.solve(result.best, certify);
  result.leader_payoff = expected_leader_payoff(*scenario.leader, result.best_solution.outcomes);
  result.best_solution.leader_payoff = result.leader_payoff;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace smg
