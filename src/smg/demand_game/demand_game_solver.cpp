#include "smg/demand_game/demand_game_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <span>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include "smg/demand_game/best_response_dynamics.hpp"
#include "smg/demand_game/general_stage_game.hpp"
#include "smg/demand_game/stage_game.hpp"
#include "smg/util/error.hpp"
#include "smg/util/parallel_for.hpp"

namespace smg {
namespace {

// Users are processed in blocks of fixed size so that a block's values stay in cache
// across stage games, and partial sums are reduced in block order: the bytes of the
// result do not depend on the number of threads.
constexpr std::size_t kBlock = 4096;

struct StagePartials {
  double linear = 0, squares = 0, gap = 0;
};
static_assert(sizeof(StagePartials) == 3 * sizeof(double), "partials are exchanged as doubles");

// The processes' parts of n users: whole blocks (process_part of the blocks), so that each
// block's partial sums are the serial run's.
std::vector<ProcessPart> user_parts(std::size_t n, int size) {
  const auto blocks = static_cast<std::int64_t>((n + kBlock - 1) / kBlock);
  const auto users = static_cast<std::int64_t>(n), block = static_cast<std::int64_t>(kBlock);
  std::vector<ProcessPart> parts;
  for (int r = 0; r < size; ++r) {
    const ProcessPart b = process_part(blocks, r, size);
    const std::int64_t first = std::min(users, b.first * block), last = std::min(users, (b.first + b.count) * block);
    parts.push_back({first, last - first});
  }
  return parts;
}

// The users the pass evaluates, [from, to) with `from` at the start of a block, and where it
// writes them: user i's demand at stage game s to profile[s·stride + i − base], its value to
// values[i − base].
struct PassRange {
  std::size_t from = 0, to = 0, stride = 0, base = 0;
};

// What the pass needs of one stage game. The NE gap (docs/model.md 4.4) of user i at d is
// f(BR) − f(d) where f(x) = c·x − a·x², c = θ_i − b − a·D_−i; d is a best response iff
// neither f(d + 1) − f(d) = c − a(2d + 1) nor f(d − 1) − f(d) = a(2d − 1) − c is > 0, i.e.
// iff b + a(D − 1) ≤ θ_i − a·d and θ_i − a(d + 1) ≤ b + a·D. Users clear of both bounds by
// `margin` (far more than the rounding of either side) have gain exactly 0 and skip the
// exact computation, which StageGame::best_response_gain does for the others.
struct StagePlan {
  double probability = 0, b = 0, price = 0, total = 0;
  double down_bound = 0, up_bound = 0;  // b + a(D − 1) + margin, b + a·D − margin
};

StagePlan plan_stage(const StageOutcome& o, double largest_theta, std::int32_t largest_dmax) {
  StagePlan p;
  p.probability = o.probability;
  p.b = o.b;
  p.price = o.price;
  p.total = o.total_demand;
  const double scale = largest_theta + std::abs(o.b) + o.a * (o.total_demand + 2.0 * largest_dmax + 2);
  const double margin = 1e-12 * scale;
  p.down_bound = o.b + o.a * (o.total_demand - 1) + margin;
  p.up_bound = o.b + o.a * o.total_demand - margin;
  return p;
}

/// Every stage game of `outcomes` and its plan, in the outcomes' order.
struct StagePlans {
  std::vector<StageGame> games;
  std::vector<StagePlan> plans;
};
StagePlans plan_stages(const Population& users, const std::vector<StageOutcome>& outcomes, double largest_theta,
                       std::int32_t largest_dmax) {
  StagePlans out;
  out.games.reserve(outcomes.size());
  for (const StageOutcome& o : outcomes) {
    out.games.emplace_back(users, StageCoefficients{o.a, o.b});
    out.plans.push_back(plan_stage(o, largest_theta, largest_dmax));
  }
  return out;
}

// A user's demand d with the values of its last unit taken, θ − a·d, and of the first one
// not taken, θ − a·(d + 1): the NE-gap filter reads them.
struct Choice {
  std::int32_t d;
  double below, next;
};

// The potential maximiser's demands at one stage game (PotentialMaximiser::Threshold),
// user by user in index order: the estimate ⌊(θ − τ)/a⌋ and a check of both neighbouring
// units, which rounding fails only in rare cases that threshold_demand steps through.
// Every user's last unit taken is worth ≥ τ and its first not taken ≤ τ, so the NE-gap
// filter (StagePlan) is needed only on a side where τ itself is not clear of the bound.
struct ThresholdDemands {
  double a, inv_a, tau;
  std::size_t cut;
  std::int32_t cut_units;

  explicit ThresholdDemands(const PotentialMaximiser::Threshold& t)
      : a(t.a), inv_a(t.inv_a), tau(t.tau), cut(t.cut), cut_units(t.cut_units) {}

  bool check_down(const StagePlan& st) const { return !(tau >= st.down_bound); }
  bool check_up(const StagePlan& st) const { return !(tau <= st.up_bound); }

  /// Calls visit(i, dmin_i, dmax_i, choice) for users from..to−1 in order.
  template <class Bounds, class Visit>
  void each(std::size_t from, std::size_t to, const double* theta, Bounds bounds, Visit&& visit) const {
    const std::size_t split = std::clamp(cut, from, to);
    range<true>(from, split, theta, bounds, visit);
    if (split == to) return;
    if (cut < from) {  // the cut is in an earlier block (or process): every user here is above it
      range<false>(from, to, theta, bounds, visit);
      return;
    }
    const std::int32_t lo = bounds.dmin(cut), hi = bounds.dmax(cut);
    visit(cut, lo, hi, choice(theta[cut], threshold_demand<false>(theta[cut], lo, hi, a, inv_a, tau) + cut_units));
    range<false>(cut + 1, to, theta, bounds, visit);
  }

  template <bool Inclusive, class Bounds, class Visit>
  void range(std::size_t from, std::size_t to, const double* theta, Bounds bounds, Visit& visit) const {
    for (std::size_t i = from; i < to; ++i) {
      const std::int32_t lo = bounds.dmin(i), hi = bounds.dmax(i);
      const Choice c = choice(theta[i], static_cast<std::int32_t>(clip((theta[i] - tau) * inv_a, lo, hi)));
      const bool low = (c.d > lo) & !(Inclusive ? c.below >= tau : c.below > tau);
      const bool high = (c.d < hi) & (Inclusive ? c.next >= tau : c.next > tau);
      if (low | high) [[unlikely]]
        visit(i, lo, hi, exact<Inclusive>(theta[i], lo, hi));
      else
        visit(i, lo, hi, c);
    }
  }

  Choice choice(double theta, std::int32_t d) const {
    const double x = d;
    return {d, theta - a * x, theta - a * (x + 1)};
  }
  // r clipped to [lo, hi] (NaN to lo) without a branch: whether a user is at a bound is
  // unpredictable, and a mispredicted branch costs more than the whole rest.
  static double clip(double r, std::int32_t lo, std::int32_t hi) {
#ifdef __SSE2__
    return _mm_cvtsd_f64(_mm_min_sd(_mm_max_sd(_mm_set_sd(r), _mm_set_sd(lo)), _mm_set_sd(hi)));
#else
    return r > lo ? (r < hi ? r : hi) : lo;
#endif
  }
  template <bool Inclusive>
  [[gnu::noinline]] Choice exact(double theta, std::int32_t lo, std::int32_t hi) const {
    return choice(theta, threshold_demand<Inclusive>(theta, lo, hi, a, inv_a, tau));
  }
};

// Demands given per user (FIP's profile) at one stage game.
struct GivenDemands {
  const std::int32_t* d;
  double a;

  bool check_down(const StagePlan&) const { return true; }
  bool check_up(const StagePlan&) const { return true; }

  template <class Bounds, class Visit>
  void each(std::size_t from, std::size_t to, const double* theta, Bounds bounds, Visit&& visit) const {
    for (std::size_t i = from; i < to; ++i) {
      const std::int32_t x = d[i];
      visit(i, bounds.dmin(i), bounds.dmax(i),
            Choice{x, theta[i] - a * static_cast<double>(x), theta[i] - a * static_cast<double>(x + 1)});
    }
  }
};

// A time-of-use stage game's demands (DemandGameSolver::solve): every user answers alone, dmax
// if θ > P, else dmin, computed where they are read (the certificate alone stores no profile).
struct SeparableDemands {
  double price, a;

  bool check_down(const StagePlan&) const { return true; }
  bool check_up(const StagePlan&) const { return true; }

  template <class Bounds, class Visit>
  void each(std::size_t from, std::size_t to, const double* theta, Bounds bounds, Visit&& visit) const {
    for (std::size_t i = from; i < to; ++i) {
      const std::int32_t lo = bounds.dmin(i), hi = bounds.dmax(i);
      const std::int32_t x = theta[i] > price ? hi : lo;
      visit(i, lo, hi, Choice{x, theta[i] - a * static_cast<double>(x), theta[i] - a * static_cast<double>(x + 1)});
    }
  }
};

// D_i per user, or one D for all (constant bounds in the loop).
struct UserBounds {
  const std::int32_t *lo, *hi;
  std::int32_t dmin(std::size_t i) const { return lo[i]; }
  std::int32_t dmax(std::size_t i) const { return hi[i]; }
};
struct SharedBounds {
  std::int32_t lo, hi;
  std::int32_t dmin(std::size_t) const { return lo; }
  std::int32_t dmax(std::size_t) const { return hi; }
};

/// Calls `pass` with the demand bounds of the users in [from, from + count): SharedBounds when
/// every one has the same D_i (constant bounds in the loop), else UserBounds. Nothing when empty.
template <class Pass>
void with_demand_bounds(const Population& users, std::size_t from, std::size_t count, Pass&& pass) {
  if (count == 0) return;
  bool single = true;
  for (std::size_t i = from + 1; i < from + count && single; ++i)
    single = users.dmin[i] == users.dmin[from] && users.dmax[i] == users.dmax[from];
  if (single)
    pass(SharedBounds{users.dmin[from], users.dmax[from]});
  else
    pass(UserBounds{users.dmin.data(), users.dmax.data()});
}

// One pass per block of users over every stage game: each demand is found (`demands(s)`
// gives stage game s's) and stored, and the values, potential partials and NE gap
// accumulated with it.
template <class Stored, class Bounds, class StageDemands>
void fused_pass(const Population& users, const std::vector<StageGame>& games, const std::vector<StagePlan>& plans,
                Bounds bounds, StageDemands demands, Stored* profile, double* values,
                std::vector<StagePartials>& partials, PassRange range) {
  const std::size_t n = range.to;
  const std::size_t S = plans.size();
  const std::size_t blocks = (range.to - range.from + kBlock - 1) / kBlock;
  const double* theta = users.theta.data();
  const std::size_t base = range.base;
  parallel_for(0, static_cast<std::int64_t>(blocks), blocks > 1, Schedule::Dynamic, [&](std::int64_t block) {
    const auto blk = static_cast<std::size_t>(block);
    const std::size_t lo = range.from + blk * kBlock, hi = std::min(n, lo + kBlock);
    std::fill(values + (lo - base), values + (hi - base), 0.0);
    for (std::size_t s = 0; s < S; ++s) {
      const StagePlan st = plans[s];  // locals: the byte stores below may alias anything
      const auto demand = demands(s);
      const bool down = demand.check_down(st), up = demand.check_up(st);
      Stored* const out = profile + s * range.stride;
      const StageGame& game = games[s];
      double linear = 0, squares = 0, gap = 0;
      // Pointers by value: a byte store may alias anything, a pointer in a register not.
      auto visit = [out, values, theta, base, st, down, up, &game, &linear, &squares, &gap](
                       std::size_t i, std::int32_t dmin, std::int32_t dmax, const Choice& c) {
        out[i - base] = static_cast<Stored>(c.d);
        const double xd = c.d;
        values[i - base] += st.probability * (theta[i] - st.price) * xd;  // Pr·g_i, g_i = (θ_i − P)·d_i
        if ((down & (c.d > dmin) & (c.below < st.down_bound)) | (up & (c.d < dmax) & (c.next > st.up_bound)))
            [[unlikely]]
          gap = std::max(gap, game.best_response_gain(i, c.d, st.total));
        linear += (theta[i] - st.b) * xd;
        squares += xd * xd;
      };
      demand.each(lo, hi, theta, bounds, visit);
      partials[blk * S + s] = {linear, squares, gap};
    }
  });
}

// The NE gap alone (DemandGameOptions::certificate): fused_pass's filter and exact gains at the
// stage games marked in `needed`, without storing demands or values; gaps[blk·S + s] as
// fused_pass's partials' gap (0 where not needed: there the filter passes no user).
template <class Bounds, class StageDemands>
void gap_pass(const Population& users, const std::vector<StageGame>& games, const std::vector<StagePlan>& plans,
              const std::vector<char>& needed, Bounds bounds, StageDemands demands, std::vector<double>& gaps,
              PassRange range) {
  const std::size_t S = plans.size();
  const std::size_t blocks = (range.to - range.from + kBlock - 1) / kBlock;
  const double* theta = users.theta.data();
  parallel_for(0, static_cast<std::int64_t>(blocks), blocks > 1, Schedule::Dynamic, [&](std::int64_t block) {
    const auto blk = static_cast<std::size_t>(block);
    const std::size_t lo = range.from + blk * kBlock, hi = std::min(range.to, lo + kBlock);
    for (std::size_t s = 0; s < S; ++s) {
      if (!needed[s]) continue;
      const StagePlan st = plans[s];
      const auto demand = demands(s);
      const bool down = demand.check_down(st), up = demand.check_up(st);
      const StageGame& game = games[s];
      double gap = 0;
      auto visit = [st, down, up, &game, &gap](std::size_t i, std::int32_t dmin, std::int32_t dmax, const Choice& c) {
        if ((down & (c.d > dmin) & (c.below < st.down_bound)) | (up & (c.d < dmax) & (c.next > st.up_bound)))
            [[unlikely]]
          gap = std::max(gap, game.best_response_gain(i, c.d, st.total));
      };
      demand.each(lo, hi, theta, bounds, visit);
      gaps[blk * S + s] = gap;
    }
  });
}

// The selection of best-response dynamics in words: how it stopped, and which profile it kept.
std::string general_game_selection(const BestResponseDynamicsResult& r, const FipOptions& options) {
  std::string kept;
  if (r.trace.converged)
    kept = "converged: no user gains more than the tolerance";
  else if (r.cycle_length > 0)
    kept = fmt::format("NOT converged: the process cycles (a profile repeated after {} moves)", r.cycle_length);
  else
    kept = fmt::format("NOT converged: stopped at the cap of {} moves", options.max_iterations);
  if (!r.trace.converged)
    kept += r.kept_last ? "; the last profile is kept (the smallest NE gap seen)"
                        : fmt::format(
                              "; the profile with the smallest NE gap seen (the one iteration {} started from) "
                              "is kept, not the last",
                              r.kept_iteration);
  return fmt::format(
      "a general game (the price is nonlinear in demand: no exact potential); each move a user's exact best "
      "response by a scan of its demand range, from a random pure profile (seed {}); {}",
      options.seed, kept);
}

}  // namespace

void require_solver_fits_rule(const PricingRule& pricing, DemandSolverKind solver) {
  if (!pricing.affine() && solver == DemandSolverKind::Potential)
    throw Error("solver",
                fmt::format("is \"potential\", the exact potential maximiser, but [pricing] rule = \"{}\" with "
                            "alpha_high ≠ alpha is nonlinear in total demand, so its stage games are not exact "
                            "potential games (docs/model.md 3.3a: a 4-cycle of unilateral moves whose payoff changes "
                            "do not sum to 0). Use solver = \"fip\" (--solver fip): best-response dynamics as a "
                            "general game, certified by the exact NE gap of its profile",
                            kPriceRuleFamilies.name(pricing.family)));
}

DemandSolverKind parse_solver_kind(const std::string& name) { return kDemandSolverKinds.parse(name, "solver"); }

DemandGameSolver::DemandGameSolver(const Scenario& scenario) : DemandGameSolver(scenario, one_process()) {}

DemandGameSolver::DemandGameSolver(const Scenario& scenario, const ProcessGroup& group)
    : parts_(user_parts(scenario.users.size(), group.size())),
      scenario_(scenario),
      group_(&group),
      maximiser_(scenario.users, group, parts_[static_cast<std::size_t>(group.rank())]),
      reach_(scenario.chain.reach_probabilities()) {
  scenario.users.require_linear_utility("the demand game G2");
  const Population& u = scenario.users;
  for (std::size_t i = 0; i < u.size(); ++i) {
    max_total_demand_ += u.dmax[i];
    max_own_demand_ = std::max<double>(max_own_demand_, u.dmax[i]);
    units_ += u.dmax[i] - u.dmin[i];
    largest_theta_ = std::max(largest_theta_, u.theta[i]);
    largest_dmax_ = std::max(largest_dmax_, u.dmax[i]);
  }
}

double DemandGameSolver::operations(const DemandGameOptions& options) const {
  if (options.solver == DemandSolverKind::Fip) return 0;
  const double n = static_cast<double>(scenario_.users.size());
  // The certificate alone needs τ (the profile's search) and a pass over the users only at the stage
  // games whose τ is not clear of a bound, which are not known beforehand and are few (none on the
  // bundled scenarios' grids): it counts the search, not the pass.
  const bool by_threshold = options.profiles || options.certificate;
  const double per_stage = maximiser_.operations(by_threshold) + (options.profiles ? 2 * n : 0);
  return static_cast<double>(scenario_.chain.stage_games()) * per_stage;
}

DemandGameSolution DemandGameSolver::solve(const PricingRule& pricing, const DemandGameOptions& options) const {
  const auto start = std::chrono::steady_clock::now();
  const RenewableChain& chain = scenario_.chain;
  const Population& users = scenario_.users;
  const std::size_t n = users.size();
  if (const double work = operations(options); work > kMaxSolveOperations)
    throw Error("users", fmt::format("solving the demand game for {} users with {:.0f} demand units (Σ dmax − dmin) "
                                     "over {} stage games needs about {:.2g} steps, more than the limit of {:.0e} "
                                     "(about half an hour); reduce the demand ranges or the number of users",
                                     n, units_, chain.stage_games(), work, kMaxSolveOperations));
  validate_pricing_on_chain(pricing, chain, n);
  validate_payoff_range(pricing, chain, n, max_total_demand_, max_own_demand_,
                        scenario_.leader ? &*scenario_.leader : nullptr);
  require_solver_fits_rule(pricing, options.solver);
  SMG_CHECK(pricing.affine() || options.profiles, "a general game is solved with profiles");

  DemandGameSolution solution;
  solution.pricing = pricing;
  solution.users = n;
  solution.stages = chain.stages();
  solution.levels = chain.levels();
  const int S = chain.stage_games();
  std::vector<StageCoefficients> coefficients(S);
  solution.outcomes.resize(S);
  for (int t = 0; t < chain.stages(); ++t)
    for (int l = 0; l < chain.levels(); ++l) {
      const int s = t * chain.levels() + l;
      StageOutcome& o = solution.outcomes[s];
      o.t = t;
      o.level = l;
      o.omega = chain.level(l);
      o.e = chain.energy(t, l);
      o.probability = reach_[s];
      coefficients[s] = pricing.coefficients(t, l, o.e, n);
      o.a = coefficients[s].a;
      o.b = coefficients[s].b;
    }

  // The lower level: per stage game the maximiser's threshold (profiles are written in
  // the evaluation pass below), or FIP's whole profile.
  std::vector<double> totals(S);
  std::vector<PotentialMaximiser::Threshold> thresholds;
  FipResult fip;
  if (!pricing.depends_on_demand()) {
    // Time-of-use (docs/model.md "Price rules and the potential"): P does not depend on D, so
    // user i's stage payoff (θ_i − P)·d_i does not depend on the others and each user answers
    // alone: dmax_i if θ_i > P, else dmin_i (at θ_i = P every demand is as good; the lower).
    solution.solver = "separable";
    solution.selection =
        "time-of-use: the price does not depend on demand, so every user answers alone "
        "(d = dmax if θ > P, else dmin)";
    if (options.profiles) fip.demands.resize(static_cast<std::size_t>(S) * n);
    for (int s = 0; s < S; ++s) {
      const double price = coefficients[s].b;
      std::int64_t total = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const std::int32_t d = users.theta[i] > price ? users.dmax[i] : users.dmin[i];
        total += d;
        if (options.profiles) fip.demands[static_cast<std::size_t>(s) * n + i] = d;
      }
      totals[s] = static_cast<double>(total);
    }
  } else if (!pricing.affine()) {
    // docs/model.md 3.3a: no exact potential, so FIP runs as best-response dynamics of a general game.
    std::vector<TwoTierPrice> prices(S);
    for (int s = 0; s < S; ++s) {
      const StageOutcome& o = solution.outcomes[s];
      prices[s] = pricing.stage_price(o.t, o.level, o.e, n);
    }
    BestResponseDynamicsResult brd = run_best_response_dynamics(users, prices, reach_, options.fip);
    solution.solver = "best-response dynamics (general game)";
    solution.selection = general_game_selection(brd, options.fip);
    solution.fip = std::move(brd.trace);
    totals = brd.totals;
    fip.demands = std::move(brd.demands);
  } else if (options.solver == DemandSolverKind::Potential) {
    solution.solver = "potential";
    solution.selection = "global maximiser of the stage potential (greedy, ties to the lower user index)";
    const bool by_threshold = options.profiles || options.certificate;  // the certificate reads τ
    if (by_threshold) thresholds.resize(S);
    for (int s = 0; s < S; ++s) {
      if (by_threshold) {
        thresholds[s] = maximiser_.threshold(coefficients[s]);
        totals[s] = static_cast<double>(thresholds[s].total);
      } else {
        totals[s] = static_cast<double>(maximiser_.total(coefficients[s]));
      }
    }
  } else {
    SMG_CHECK(options.profiles, "FIP always produces profiles");
    solution.solver = "fip";
    fip = run_fip(users, coefficients, reach_, options.fip);
    solution.selection = fmt::format("FIP best-response process from a random pure profile (seed {}){}",
                                     options.fip.seed, fip.trace.converged ? "" : ", NOT converged");
    solution.fip = std::move(fip.trace);
    totals = fip.totals;
  }
  for (int s = 0; s < S; ++s) {
    StageOutcome& o = solution.outcomes[s];
    o.total_demand = totals[s];
    o.price =
        pricing.affine() ? o.a * o.total_demand + o.b : pricing.stage_price(o.t, o.level, o.e, n).price(o.total_demand);
    o.controllable = o.total_demand - o.e;
  }
  if (!pricing.affine())
    evaluate_general_profiles(solution, fip.demands);
  else if (options.profiles)
    evaluate_profiles(solution, thresholds, fip.demands);
  else if (options.certificate)
    evaluate_gaps(solution, thresholds, fip.demands);
  solution.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return solution;
}

void DemandGameSolver::evaluate_general_profiles(DemandGameSolution& solution,
                                                 const std::vector<std::int32_t>& demands) const {
  const Population& users = scenario_.users;
  const std::size_t n = users.size();
  const std::size_t S = solution.outcomes.size();
  std::int32_t largest_dmax = 0;
  for (std::size_t i = 0; i < n; ++i) largest_dmax = std::max(largest_dmax, users.dmax[i]);
  solution.demands = DemandProfile::from_values(demands, S, n);
  solution.values = LargeBuffer<double>(n);
  std::fill(solution.values.data(), solution.values.data() + n, 0.0);
  double gap = 0;
  for (std::size_t s = 0; s < S; ++s) {
    StageOutcome& o = solution.outcomes[s];
    const std::span<const std::int32_t> d = std::span(demands).subspan(s * n, n);
    const GeneralStageGame game(users, solution.pricing.stage_price(o.t, o.level, o.e, n));
    for (std::size_t i = 0; i < n; ++i)
      solution.values[i] += o.probability * (users.theta[i] - o.price) * static_cast<double>(d[i]);
    o.potential.reset();  // a general game has none
    o.ne_gap = game.ne_gap(d);
    gap = std::max(gap, *o.ne_gap);
  }
  solution.ne_gap = gap;
  solution.expected_potential.reset();
}

void DemandGameSolver::evaluate_profiles(DemandGameSolution& solution,
                                         const std::vector<PotentialMaximiser::Threshold>& thresholds,
                                         const std::vector<std::int32_t>& fip_demands) const {
  const Population& users = scenario_.users;
  const std::size_t n = users.size();
  const std::size_t S = solution.outcomes.size();
  const std::int32_t largest_dmax = largest_dmax_;
  const StagePlans staged = plan_stages(users, solution.outcomes, largest_theta_, largest_dmax_);
  const std::vector<StageGame>& games = staged.games;  // references, not a structured binding: lambdas capture them
  const std::vector<StagePlan>& plans = staged.plans;
  // Across processes (the maximiser's thresholds only) each evaluates its part and keeps its
  // users' demands and values (DemandGameSolution::parts).
  const bool shared = !thresholds.empty() && group_->size() > 1;
  const ProcessPart part =
      shared ? parts_[static_cast<std::size_t>(group_->rank())] : ProcessPart{0, static_cast<std::int64_t>(n)};
  const auto from = static_cast<std::size_t>(part.first), count = static_cast<std::size_t>(part.count);
  const PassRange range{from, from + count, count, from};
  const std::size_t blocks = (count + kBlock - 1) / kBlock;
  std::vector<StagePartials> partials(blocks * S);
  solution.demands = DemandProfile(S, count, largest_dmax);
  solution.values = LargeBuffer<double>(count);
  solution.demands.visit([&](auto* profile) {
    auto pass = [&](auto bounds) {
      if (thresholds.empty()) {
        const std::int32_t* d = fip_demands.data();
        auto given = [&](std::size_t s) { return GivenDemands{d + s * n, solution.outcomes[s].a}; };
        fused_pass(users, games, plans, bounds, given, profile, solution.values.data(), partials, range);
      } else {
        auto greedy = [&](std::size_t s) { return ThresholdDemands(thresholds[s]); };
        fused_pass(users, games, plans, bounds, greedy, profile, solution.values.data(), partials, range);
      }
    };
    with_demand_bounds(users, from, count, pass);
  });
  if (shared) {
    // Every block's partials to every process, in block order (rank order), so that each adds
    // them up as the serial run does.
    std::vector<std::size_t> sizes;
    for (const ProcessPart& p : parts_)
      sizes.push_back((static_cast<std::size_t>(p.count) + kBlock - 1) / kBlock * S * 3);
    std::vector<StagePartials> all(std::accumulate(sizes.begin(), sizes.end(), std::size_t{0}) / 3);
    group_->all_gather(std::span(reinterpret_cast<const double*>(partials.data()), partials.size() * 3), sizes,
                       std::span(reinterpret_cast<double*>(all.data()), all.size() * 3));
    partials = std::move(all);
    solution.parts = parts_;
    solution.group = group_;
  }
  const std::size_t all_blocks = partials.size() / std::max<std::size_t>(S, 1);
  double gap = 0, expected = 0;
  for (std::size_t s = 0; s < S; ++s) {
    StagePartials total;
    for (std::size_t blk = 0; blk < all_blocks; ++blk) {
      const StagePartials& p = partials[blk * S + s];
      total.linear += p.linear;
      total.squares += p.squares;
      total.gap = std::max(total.gap, p.gap);
    }
    StageOutcome& o = solution.outcomes[s];
    o.potential = total.linear - 0.5 * o.a * (total.squares + o.total_demand * o.total_demand);
    o.ne_gap = total.gap;
    gap = std::max(gap, total.gap);
    expected += o.probability * *o.potential;
  }
  solution.ne_gap = gap;
  solution.expected_potential = expected;
}

void DemandGameSolver::evaluate_gaps(DemandGameSolution& solution,
                                     const std::vector<PotentialMaximiser::Threshold>& thresholds,
                                     const std::vector<std::int32_t>& fip_demands) const {
  SMG_CHECK(fip_demands.empty(), "the certificate alone reads no stored profile");
  const Population& users = scenario_.users;
  const std::size_t n = users.size();
  const std::size_t S = solution.outcomes.size();
  const StagePlans staged = plan_stages(users, solution.outcomes, largest_theta_, largest_dmax_);
  const std::vector<StageGame>& games = staged.games;  // references, not a structured binding: lambdas capture them
  const std::vector<StagePlan>& plans = staged.plans;
  // Which stage games need a pass (the same on every process: τ, the cut, the plans and the counts
  // are): every time-of-use one; with the maximiser's threshold only those where a user may be
  // flagged. Down: a user's last unit taken is worth ≥ τ, so none is flagged if τ is clear of the
  // down bound. Up: a user is flagged if its first unit not taken is worth more than the up bound;
  // τ clear of it rules that out, and so does a count when τ is not (the last unit taken worth more
  // than b + a·D, common with many users): if every unit worth ≥ τ is taken (no tie split, cut = n)
  // the M taken units are N(≥ τ), and an untaken one above the bound exists iff N(> bound) > M,
  // counted in the pass's own arithmetic (θ − a·q against the bound, threshold_demand).
  std::vector<char> needed(S, 1);
  if (!thresholds.empty())
    for (std::size_t s = 0; s < S; ++s) {
      const PotentialMaximiser::Threshold& t = thresholds[s];
      const ThresholdDemands d(t);
      bool up = d.check_up(plans[s]);
      if (up && (std::isinf(t.tau) || t.cut >= n)) {
        const std::int64_t taken =
            std::isinf(t.tau) ? 0 : maximiser_.units_above(t.a, std::nextafter(t.tau, -HUGE_VAL));
        up = maximiser_.units_above(t.a, plans[s].up_bound) > taken;
      }
      needed[s] = d.check_down(plans[s]) || up;
    }
  for (StageOutcome& o : solution.outcomes) o.ne_gap = 0.0;
  solution.ne_gap = 0.0;
  if (std::none_of(needed.begin(), needed.end(), [](char x) { return x != 0; })) return;

  // As evaluate_profiles: across processes (the maximiser's thresholds) each its part.
  const bool shared = !thresholds.empty() && group_->size() > 1;
  const ProcessPart part =
      shared ? parts_[static_cast<std::size_t>(group_->rank())] : ProcessPart{0, static_cast<std::int64_t>(n)};
  const auto from = static_cast<std::size_t>(part.first), count = static_cast<std::size_t>(part.count);
  const PassRange range{from, from + count, count, from};
  const std::size_t blocks = (count + kBlock - 1) / kBlock;
  std::vector<double> gaps(blocks * S, 0.0);
  auto pass = [&](auto bounds) {
    if (thresholds.empty()) {
      auto separable = [&](std::size_t s) { return SeparableDemands{solution.outcomes[s].b, solution.outcomes[s].a}; };
      gap_pass(users, games, plans, needed, bounds, separable, gaps, range);
    } else {
      auto greedy = [&](std::size_t s) { return ThresholdDemands(thresholds[s]); };
      gap_pass(users, games, plans, needed, bounds, greedy, gaps, range);
    }
  };
  with_demand_bounds(users, from, count, pass);
  std::vector<double> stage_gap(S, 0.0);
  for (std::size_t blk = 0; blk < blocks; ++blk)
    for (std::size_t s = 0; s < S; ++s) stage_gap[s] = std::max(stage_gap[s], gaps[blk * S + s]);
  if (shared) {  // the largest over the processes' parts
    const std::vector<std::size_t> sizes(static_cast<std::size_t>(group_->size()), S);
    std::vector<double> all(S * sizes.size());
    group_->all_gather(std::span<const double>(stage_gap), sizes, std::span<double>(all));
    for (std::size_t r = 0; r < sizes.size(); ++r)
      for (std::size_t s = 0; s < S; ++s) stage_gap[s] = std::max(stage_gap[s], all[r * S + s]);
  }
  for (std::size_t s = 0; s < S; ++s) {
    solution.outcomes[s].ne_gap = stage_gap[s];
    *solution.ne_gap = std::max(*solution.ne_gap, stage_gap[s]);
  }
}

}  // namespace smg
