#include "smg/leader/exact_pricing.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <queue>
#include <unordered_map>

#include "smg/leader/indicators.hpp"
#include "smg/leader/leader_payoff.hpp"
#include "smg/util/error.hpp"
#include "smg/util/parallel_for.hpp"

namespace smg {
namespace {

/// One stage game of a 2-D problem: a = α/denom_a, b = β/denom_b (PricingRule::coefficients'
/// arithmetic), its reach probability, renewable energy and stage (0-based t).
struct Game {
  double denom_a = 1, denom_b = 1, reach = 0, e = 0;
  int stage = 0;
  StageCoefficients at(double alpha, double beta) const { return {alpha / denom_a, beta / denom_b}; }
  /// Its part of the revenue, reach·(a·D + b)·D, at coefficients k and total d.
  double revenue(StageCoefficients k, double d) const { return reach * (k.a * d + k.b) * d; }
};

/// The totals D*_s of a problem's stage games at one point, U there (its part), and whether
/// the point satisfies the constraints (with how far it misses them).
struct Corner {
  std::vector<std::int64_t> totals;
  double payoff = 0;
  bool feasible = true;
  ConstraintMiss miss;
};

struct Box {
  double a1, a2, b1, b2;  // [α1, α2] × [β1, β2]
  double upper;           // the bound of U on the box (−∞: no feasible point in it)
};
struct ByUpper {
  bool operator()(const Box& x, const Box& y) const { return x.upper < y.upper; }
};

struct PointHash {
  std::size_t operator()(const std::pair<double, double>& p) const {
    return std::hash<double>{}(p.first) * 1000003u ^ std::hash<double>{}(p.second);
  }
};

/// A half-plane n_α·α + n_β·β ≤ c of the prices.
struct HalfPlane {
  double na, nb, c;
  double side(double alpha, double beta) const { return na * alpha + nb * beta - c; }
};

/// The polygon `points` (in order) cut by `h` (Sutherland–Hodgman); empty if nothing is left.
std::vector<std::pair<double, double>> cut(const std::vector<std::pair<double, double>>& points, const HalfPlane& h) {
  std::vector<std::pair<double, double>> out;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& [pa, pb] = points[i];
    const auto& [qa, qb] = points[(i + 1) % points.size()];
    const double sp = h.side(pa, pb), sq = h.side(qa, qb);
    if (sp <= 0) out.emplace_back(pa, pb);
    if ((sp < 0 && sq > 0) || (sp > 0 && sq < 0)) {
      const double t = sp / (sp - sq);
      out.emplace_back(pa + t * (qa - pa), pb + t * (qb - pb));
    }
  }
  return out;
}

/// Whether a value at its most favourable still misses its limit (the checks' tolerance).
bool misses(double value, double limit, bool upper) {
  const double slack = upper ? limit - value : value - limit;
  return slack < -kConstraintTolerance * std::max(1.0, std::abs(limit));
}

constexpr double kNoPoint = -std::numeric_limits<double>::infinity();

/// One 2-D branch and bound over the games of one problem.
class Problem {
 public:
  Problem(const PotentialMaximiser& maximiser, const LeaderCosts& costs, std::vector<Game> games,
          const ExactPricingOptions& options, const TariffConstraints& constraints)
      : maximiser_(maximiser), costs_(costs), games_(std::move(games)), options_(options), constraints_(constraints) {
    if (!constraints_.any()) return;  // the kinds serve the constraints' combined bound only
    std::unordered_map<std::pair<double, double>, std::size_t, PointHash> kinds;
    kind_.reserve(games_.size());
    for (const Game& g : games_) kind_.push_back(kinds.try_emplace({g.denom_a, g.denom_b}, kinds.size()).first->second);
    kinds_ = kinds.size();
  }

  ExactStageOptimum solve() {
    ExactStageOptimum out;
    const ExactPricingOptions& o = options_;
    Box root{o.alpha_low, o.alpha_high, o.beta_low, o.beta_high, 0};
    best_ = {o.alpha_high, o.beta_high, kNoPoint};
    std::priority_queue<Box, std::vector<Box>, ByUpper> open;
    double closed_upper = kNoPoint;  // pruned or unsplittable boxes
    auto consider = [&](Box box) {
      ++boxes_;
      if (!evaluate(box)) {  // exact: its maximum is a corner value (or an LP vertex's)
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
    out.feasible = best_.payoff > kNoPoint;
    out.alpha = best_.alpha;
    out.beta = best_.beta;
    out.leader_payoff = best_.payoff;
    out.upper_bound = std::max({best_.payoff, closed_upper, open.empty() ? closed_upper : open.top().upper});
    out.converged = out.feasible && out.upper_bound - best_.payoff <= tolerance();
    const double rounding = 1e-12 * std::max(1.0, std::abs(best_.payoff));
    out.attained = out.feasible && out.upper_bound - best_.payoff <= rounding;
    out.boxes = boxes_;
    out.corner_solves = static_cast<std::int64_t>(cache_.size() * games_.size());
    return out;
  }

  /// The evaluated point that misses the constraints by the least (when none is feasible).
  const std::pair<std::pair<double, double>, ConstraintMiss>& nearest() const { return nearest_; }

 private:
  struct Best {
    double alpha, beta, payoff;
  };

  double tolerance() const {
    return best_.payoff > kNoPoint ? options_.tolerance * std::max(1.0, std::abs(best_.payoff)) : 0;
  }

  double stage_term(const Game& g, StageCoefficients c, std::int64_t total) const {
    const auto d = static_cast<double>(total);
    return g.reach * stage_leader_payoff(costs_, c.a * d + c.b, d, g.e);
  }

  /// The leader's cost C·(D − e) + ½k·(D − e − r0)² at total d (convex in d; U = revenue − cost).
  double cost(const Game& g, double d) const {
    const double miss = d - g.e - costs_.target;
    return costs_.unit_cost * (d - g.e) + 0.5 * costs_.penalty * miss * miss;
  }

  /// The leader's cost at its least over the integers of [lo, hi] (its vertex e + r0 − C/k).
  double least_cost(const Game& g, std::int64_t lo, std::int64_t hi) const {
    const double vertex = g.e + costs_.target - costs_.unit_cost / costs_.penalty;
    const double at = std::clamp(vertex, static_cast<double>(lo), static_cast<double>(hi));
    return std::min(cost(g, std::floor(at)), cost(g, std::ceil(at)));  // both in [lo, hi]: lo, hi are integers
  }

  /// The peak max_t Σ_l reach·D over the problem's stages, for totals `d(s)`.
  template <class Totals>
  double peak(Totals d) const {
    double top = 0, sum = 0;
    int stage = games_.empty() ? 0 : games_[0].stage;
    for (std::size_t s = 0; s < games_.size(); ++s) {
      if (games_[s].stage != stage) {
        top = std::max(top, sum);
        sum = 0;
        stage = games_[s].stage;
      }
      sum += games_[s].reach * static_cast<double>(d(s));
    }
    return std::max(top, sum);
  }

  /// The totals and U at (α, β), solved once (the corners of neighbouring boxes are shared).
  const Corner& corner(double alpha, double beta) {
    auto [it, inserted] = cache_.try_emplace({alpha, beta});
    Corner& c = it->second;
    if (!inserted) return c;
    c.totals.resize(games_.size());
    double revenue = 0, top = 0;
    for (std::size_t s = 0; s < games_.size(); ++s) {
      const StageCoefficients k = games_[s].at(alpha, beta);
      c.totals[s] = maximiser_.total(k);
      c.payoff += stage_term(games_[s], k, c.totals[s]);
      const auto d = static_cast<double>(c.totals[s]);
      revenue += games_[s].revenue(k, d);
      top = std::max(top, k.a * d + k.b);
    }
    if (constraints_.any()) {
      DemandResponseIndicators at;
      at.revenue = revenue;
      at.peak_demand = peak([&](std::size_t s) { return c.totals[s]; });
      const std::vector<ConstraintCheck> checks = check_constraints(constraints_, at, top, {}, {});
      c.feasible = smg::feasible(checks);
      c.miss = largest_miss(checks);
      if (!c.feasible && (nearest_.second.what.empty() || c.miss.by < nearest_.second.by))
        nearest_ = {{alpha, beta}, c.miss};
    }
    if (c.feasible && c.payoff > best_.payoff) best_ = {alpha, beta, c.payoff};
    return c;
  }

  /// Whether no point of a box whose totals lie between `high`'s and `low`'s can satisfy the
  /// constraints (each quantity at its most favourable end).
  bool infeasible(const Box& box, const Corner& high, const Corner& low) const {
    const TariffConstraints& c = constraints_;
    double revenue_lo = 0, revenue_hi = 0, top_lo = 0;
    for (std::size_t s = 0; s < games_.size(); ++s) {
      const StageCoefficients k1 = games_[s].at(box.a1, box.b1), k2 = games_[s].at(box.a2, box.b2);
      const auto d_lo = static_cast<double>(high.totals[s]), d_hi = static_cast<double>(low.totals[s]);
      revenue_lo += games_[s].revenue(k1, d_lo);
      revenue_hi += games_[s].revenue(k2, d_hi);
      top_lo = std::max(top_lo, k1.a * d_lo + k1.b);
    }
    return (c.revenue_max && misses(revenue_lo, *c.revenue_max, true)) ||
           (c.revenue_min && misses(revenue_hi, *c.revenue_min, false)) ||
           (c.price_cap && misses(top_lo, *c.price_cap, true)) ||
           (c.peak_cap && misses(peak([&](std::size_t s) { return high.totals[s]; }), *c.peak_cap, true));
  }

  /// An exact box (every D*_s constant, `d`) under constraints: revenue and the prices are
  /// linear in (α, β) there, so its best feasible point is a vertex of the box cut by their
  /// half-planes. Each vertex is solved and checked; returns the best feasible vertex's U.
  double best_vertex(const Box& box, const std::vector<std::int64_t>& d) {
    const TariffConstraints& c = constraints_;
    double ra = 0, rb = 0;  // revenue = ra·α + rb·β
    std::vector<HalfPlane> planes;
    for (std::size_t s = 0; s < games_.size(); ++s) {
      const Game& g = games_[s];
      const auto ds = static_cast<double>(d[s]);
      ra += g.reach * ds * ds / g.denom_a;
      rb += g.reach * ds / g.denom_b;
      // P_s = α·D/denom_a + β/denom_b ≤ cap; a cap the box's highest prices keep cuts nothing.
      if (c.price_cap && ds / g.denom_a * box.a2 + box.b2 / g.denom_b > *c.price_cap)
        planes.push_back({ds / g.denom_a, 1 / g.denom_b, *c.price_cap});
    }
    if (c.revenue_max) planes.push_back({ra, rb, *c.revenue_max});
    if (c.revenue_min) planes.push_back({-ra, -rb, -*c.revenue_min});
    std::vector<std::pair<double, double>> polygon{{box.a1, box.b1}, {box.a2, box.b1}, {box.a2, box.b2}, {box.a1, box.b2}};
    for (const HalfPlane& h : planes) {
      polygon = cut(polygon, h);
      if (polygon.empty()) return kNoPoint;
    }
    double upper = kNoPoint;
    for (auto [alpha, beta] : polygon) {  // inside the box, where D*_s is d (rounding kept out)
      const Corner& v = corner(std::clamp(alpha, box.a1, box.a2), std::clamp(beta, box.b1, box.b2));
      if (v.feasible) upper = std::max(upper, v.payoff);
    }
    return upper;
  }

  /// A limit with the checks' tolerance: what a feasible value is at most.
  static double loose(double limit) { return limit + kConstraintTolerance * std::max(1.0, std::abs(limit)); }

  /// The largest D*_s a feasible point of the box can have, into `hi` (starting from the lower
  /// corner's totals): with every other stage game at its least, the peak of s's stage, P_s ≥
  /// a1·D + b1 and the revenue ≥ Σ reach·(a1·D + b1)·D must stay within their limits. Without
  /// this, a box across a region boundary whose upper side breaks a limit would keep the upper
  /// side's U as its bound however small it gets. False if some stage game has no D left.
  bool feasible_totals(const Box& box, const Corner& high, std::vector<std::int64_t>& hi) const {
    const TariffConstraints& c = constraints_;
    constexpr double kRounding = 1e-7;  // a limit met within rounding keeps its D (the bound stays valid)
    double revenue_lo = 0;
    std::vector<double> stage_lo;  // Σ_l reach·D_lo of each stage, in the games' order of stages
    std::vector<std::size_t> stage_of(games_.size());
    for (std::size_t s = 0; s < games_.size(); ++s) {
      const Game& g = games_[s];
      const StageCoefficients k1 = g.at(box.a1, box.b1);
      const auto d = static_cast<double>(high.totals[s]);
      revenue_lo += g.revenue(k1, d);
      if (s == 0 || g.stage != games_[s - 1].stage) stage_lo.push_back(0);
      stage_of[s] = stage_lo.size() - 1;
      stage_lo.back() += g.reach * d;
    }
    for (std::size_t s = 0; s < games_.size(); ++s) {
      const Game& g = games_[s];
      const StageCoefficients k1 = g.at(box.a1, box.b1);
      const auto lo = static_cast<double>(high.totals[s]);
      double most = static_cast<double>(hi[s]);
      if (c.peak_cap) most = std::min(most, (loose(*c.peak_cap) - (stage_lo[stage_of[s]] - g.reach * lo)) / g.reach);
      if (c.price_cap) most = std::min(most, (loose(*c.price_cap) - k1.b) / k1.a);
      if (c.revenue_max) {  // reach·(a1·D + b1)·D ≤ the rest of the cap
        const double rest = (loose(*c.revenue_max) - (revenue_lo - g.revenue(k1, lo))) / g.reach;
        most = std::min(most, rest < 0 ? -1 : (-k1.b + std::sqrt(k1.b * k1.b + 4 * k1.a * rest)) / (2 * k1.a));
      }
      const double top = std::floor(most + kRounding);
      if (top < lo) return false;
      if (top < static_cast<double>(hi[s])) hi[s] = static_cast<std::int64_t>(top);
    }
    return true;
  }

  /// Sets box.upper; false if the box is exact (every D*_s constant on it) or holds no
  /// feasible point.
  bool evaluate(Box& box) {
    // References into the cache stay valid as it grows (unordered_map's nodes do not move).
    const Corner& high = corner(box.a2, box.b2);  // the prices' upper-right corner: the least totals
    const Corner& low = corner(box.a1, box.b1);   // lower-left: the largest totals
    const bool constrained = constraints_.any();
    if (constrained && infeasible(box, high, low)) {
      box.upper = kNoPoint;
      return false;
    }
    bool exact = true;
    for (std::size_t s = 0; s < games_.size(); ++s) {
      SMG_CHECK(high.totals[s] <= low.totals[s], "stage game {}: D* = {} at the upper corner above {} at the lower", s,
                high.totals[s], low.totals[s]);
      exact = exact && high.totals[s] == low.totals[s];
    }
    if (exact) {
      box.upper = constrained ? best_vertex(box, high.totals) : high.payoff;
      return false;
    }
    std::vector<std::int64_t> hi = low.totals;
    if (constrained && !feasible_totals(box, high, hi)) {
      box.upper = kNoPoint;
      return false;
    }
    double upper = 0, least_costs = 0;
    for (std::size_t s = 0; s < games_.size(); ++s) {
      const Game& g = games_[s];
      const std::int64_t d_lo = high.totals[s], d_hi = hi[s];
      if (constraints_.revenue_max) least_costs += g.reach * least_cost(g, d_lo, d_hi);
      const StageCoefficients k = g.at(box.a2, box.b2);
      if (d_lo == d_hi) {
        upper += stage_term(g, k, d_lo);
        continue;
      }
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
    // U = revenue − Σ reach·cost ≤ revenue_max − Σ reach·(least cost): a tighter bound near the cap.
    if (const auto& cap = constraints_.revenue_max) upper = std::min(upper, loose(*cap) - least_costs);
    if (constrained && (constraints_.revenue_min || constraints_.revenue_max || constraints_.peak_cap)) {
      // The bound above takes each stage game's best D alone, but the revenue and the peak
      // couple them: where region boundaries cross, every D at its largest may break a limit that
      // each alone keeps, and the bound would not fall however small the box. When few stage
      // games have a choice left, the bound is the best of their feasible combinations instead.
      const std::optional<double> combined = combined_bound(box, high.totals, hi);
      if (combined) upper = std::min(upper, *combined);
      if (upper == kNoPoint) {
        box.upper = kNoPoint;
        return false;
      }
    }
    box.upper = upper;
    return true;
  }

  /// The bound of U over the combinations of D_s ∈ [lo_s, hi_s] that can be feasible (revenue
  /// at the box's lower-left prices at most revenue_max, at its upper-right at least
  /// revenue_min, each stage's peak within its cap), each at (α2, β2) and at most revenue_max
  /// − its cost; kNoPoint if none can; nullopt when there are more than kCombinations.
  /// Stage games of the same coefficients (same n·e + γ1, e + γ2) have the same D* at every
  /// price, so they take one value together.
  std::optional<double> combined_bound(const Box& box, const std::vector<std::int64_t>& lo,
                                       const std::vector<std::int64_t>& hi) const {
    constexpr double kCombinations = 256;
    std::vector<std::int64_t> first(kinds_, 0), last(kinds_, 0);  // per kind of stage game
    std::vector<bool> seen(kinds_, false);
    for (std::size_t s = 0; s < games_.size(); ++s) {
      const std::size_t k = kind_[s];
      first[k] = seen[k] ? std::max(first[k], lo[s]) : lo[s];
      last[k] = seen[k] ? std::min(last[k], hi[s]) : hi[s];
      seen[k] = true;
    }
    std::vector<std::size_t> open;
    double count = 1;
    for (std::size_t k = 0; k < kinds_; ++k) {
      if (last[k] < first[k]) return kNoPoint;
      if (first[k] < last[k]) {
        open.push_back(k);
        count *= static_cast<double>(last[k] - first[k] + 1);
        if (count > kCombinations) return std::nullopt;
      }
    }
    const TariffConstraints& c = constraints_;
    std::vector<StageCoefficients> k1(games_.size()), k2(games_.size());  // the box's corners, once
    for (std::size_t s = 0; s < games_.size(); ++s) {
      k1[s] = games_[s].at(box.a1, box.b1);
      k2[s] = games_[s].at(box.a2, box.b2);
    }
    std::vector<std::int64_t> d = first;
    double best = kNoPoint;
    while (true) {
      double revenue_lo = 0, revenue_hi = 0, payoff = 0, costs = 0, peak = 0, stage_sum = 0;
      for (std::size_t s = 0; s < games_.size(); ++s) {
        const Game& g = games_[s];
        const std::int64_t ds = d[kind_[s]];
        const auto x = static_cast<double>(ds);
        revenue_lo += g.revenue(k1[s], x);
        revenue_hi += g.revenue(k2[s], x);
        payoff += stage_term(g, k2[s], ds);
        costs += g.reach * cost(g, x);
        if (s > 0 && g.stage != games_[s - 1].stage) stage_sum = 0;
        stage_sum += g.reach * x;
        peak = std::max(peak, stage_sum);
      }
      const bool can = !(c.revenue_max && misses(revenue_lo, *c.revenue_max, true)) &&
                       !(c.revenue_min && misses(revenue_hi, *c.revenue_min, false)) &&
                       !(c.peak_cap && misses(peak, *c.peak_cap, true));
      if (can) best = std::max(best, c.revenue_max ? std::min(payoff, loose(*c.revenue_max) - costs) : payoff);
      std::size_t k = 0;  // the next combination, the first open kind fastest
      for (; k < open.size(); ++k) {
        if (d[open[k]] < last[open[k]]) {
          ++d[open[k]];
          break;
        }
        d[open[k]] = first[open[k]];
      }
      if (k == open.size()) return best;
    }
  }

  const PotentialMaximiser& maximiser_;
  const LeaderCosts& costs_;
  std::vector<Game> games_;
  const ExactPricingOptions& options_;
  const TariffConstraints& constraints_;
  std::size_t kinds_ = 0;           // the distinct (denom_a, denom_b) of the games (with constraints)
  std::vector<std::size_t> kind_;  // each game's kind, 0..kinds_ − 1
  std::unordered_map<std::pair<double, double>, Corner, PointHash> cache_;
  Best best_{0, 0, 0};
  std::pair<std::pair<double, double>, ConstraintMiss> nearest_;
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
  o.constraints.validate();
  if (o.constraints.bill_increase_max)
    throw SettingsError("bill_increase_max",
                        "is not allowed with search = exact: a group's demand is not monotone in the prices (the "
                        "potential maximiser splits tied units by user), so its bill cannot bound a box; use search = "
                        "grid (the best feasible grid point)");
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
  auto games_of_stage = [&](int t) {
    std::vector<Game> games;
    for (int l = 0; l < chain.levels(); ++l) {
      const int s = t * chain.levels() + l;
      if (!(reach[s] > 0)) continue;  // a stage game never reached adds nothing to U
      const double e = chain.energy(t, l);
      games.push_back({static_cast<double>(n) * e + rule.gamma1_at(t), e + rule.gamma2_at(t), reach[s], e, t});
    }
    return games;
  };
  const TariffConstraints& constraints = options.constraints;
  if (per_stage)
    for (const auto& [field, bound] : {std::pair{"revenue_min", constraints.revenue_min},
                                       std::pair{"revenue_max", constraints.revenue_max}})
      if (bound)
        throw SettingsError(field,
                            "is not allowed with search = exact and the per-stage rule: revenue sums over the stages, "
                            "which couples the stages' problems the exact search solves one by one; use the study "
                            "rule, price_cap or peak_cap (they hold stage by stage), or search = grid");
  // The problems (one, or one per stage), searched under `with`, into `problems`; the rule at
  // their best points.
  auto search = [&](const TariffConstraints& with, std::vector<ExactStageOptimum>& problems) {
    PricingRule best = rule_at(options.alpha_high, options.beta_high);
    auto run = [&](std::vector<Game> games, int stage) {
      Problem problem(solver.maximiser(), *scenario.leader, std::move(games), options, with);
      ExactStageOptimum o = problem.solve();
      o.stage = stage;
      if (!o.feasible) {
        const auto& [at, miss] = problem.nearest();
        throw Error("constraints",
                    fmt::format("no price {}in the box satisfies them{}; the nearest point evaluated, (α, β) = ({:g}, "
                                "{:g}), misses by {:.3g} % ({}); relax the constraints or search other prices",
                                stage < 0 ? "" : fmt::format("of stage {} ", stage + 1),
                                o.boxes < options.max_boxes
                                    ? " (the branch and bound proved it)"
                                    : fmt::format(" among {} boxes (exact_max_boxes)", o.boxes),
                                at.first, at.second, 100 * miss.by, miss.what));
      }
      return o;
    };
    if (per_stage) {
      // The stages' problems are independent: in parallel, each deterministic, in stage order.
      problems.resize(static_cast<std::size_t>(chain.stages()));
      parallel_for(0, chain.stages(), chain.stages() > 1, Schedule::Dynamic, [&](std::int64_t t) {
        problems[static_cast<std::size_t>(t)] = run(games_of_stage(static_cast<int>(t)), static_cast<int>(t));
      });
      for (const ExactStageOptimum& o : problems) {
        best.stage_alpha[static_cast<std::size_t>(o.stage)] = o.alpha;
        best.stage_beta[static_cast<std::size_t>(o.stage)] = o.beta;
      }
    } else {
      std::vector<Game> games;
      for (int t = 0; t < chain.stages(); ++t)
        for (const Game& g : games_of_stage(t)) games.push_back(g);
      problems.push_back(run(std::move(games), -1));
      best.alpha = problems[0].alpha;
      best.beta = problems[0].beta;
    }
    return best;
  };
  result.best = search(constraints, result.problems);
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
  if (constraints.any()) {
    const int stages = chain.stages();
    result.checks = check_constraints(constraints, result.best_solution.outcomes, stages, {}, {});
    SMG_CHECK(feasible(result.checks), "the exact search's best point breaks the constraints: {}",
              largest_miss(result.checks).what);
    // The same search without them: what they cost, and which bind (those its answer breaks).
    std::vector<ExactStageOptimum> free;
    ExactPricingResult::Unconstrained u;
    u.best = search(TariffConstraints{}, free);
    for (const ExactStageOptimum& o : free) {
      u.leader_payoff += o.leader_payoff;
      u.supremum += o.upper_bound;
    }
    for (const ConstraintCheck& c : check_constraints(constraints, solver.solve(u.best, totals).outcomes, stages, {}, {}))
      if (!c.holds) result.binding.push_back(c.name);
    result.unconstrained = std::move(u);
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace smg
