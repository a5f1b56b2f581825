#include "smg/leader/storage_pricing.hpp"

#include <chrono>
#include <limits>

#include <fmt/format.h>

#include "smg/leader/pricing_search.hpp"
#include "smg/storage_game/result_packets.hpp"
#include "smg/util/error.hpp"
#include "smg/util/memory_budget.hpp"
#include "smg/util/packet.hpp"
#include "smg/util/parallel_for.hpp"
#include "smg/util/process_group.hpp"
#include "smg/util/save_throttle.hpp"

namespace smg {

void pack(PacketWriter& out, const StoragePricingPoint& p) {
  out.put(p.alpha), out.put(p.beta), out.put(p.leader_payoff), out.put(p.leader_standard_error), out.put(p.exact);
  out.put(p.evaluation), out.put(p.nashconv_mean), out.put(p.nashconv_sum), out.put(p.nashconv_method);
  out.put(p.certificate), out.put(p.cce_gap.has_value());
  if (p.cce_gap) pack(out, *p.cce_gap);
  out.put(p.iterations), out.put(p.converged), out.put(p.warm_start_from), out.put(p.feasible), out.put(p.checks);
}
void unpack(PacketReader& in, StoragePricingPoint& p) {
  in.get(p.alpha), in.get(p.beta), in.get(p.leader_payoff), in.get(p.leader_standard_error), in.get(p.exact);
  in.get(p.evaluation), in.get(p.nashconv_mean), in.get(p.nashconv_sum), in.get(p.nashconv_method);
  bool gap = false;
  in.get(p.certificate), in.get(gap);
  p.cce_gap.reset();
  if (gap) {
    CceGapPoint point;
    unpack(in, point);
    p.cce_gap = std::move(point);
  }
  in.get(p.iterations), in.get(p.converged), in.get(p.warm_start_from), in.get(p.feasible), in.get(p.checks);
}

namespace {

/// The first number of a journal's state (StoragePricingJournal): its layout's version.
constexpr std::uint64_t kJournalFormat = 0x736d'6770'7269'6303;  // "smgpric" 3 (points with their constraints)

StoragePricingPoint summarise(const StorageEquilibrium& eq, std::optional<std::size_t> warm_from) {
  StoragePricingPoint p;
  p.alpha = eq.pricing.alpha;
  p.beta = eq.pricing.beta;
  p.leader_payoff = eq.leader_payoff();
  p.leader_standard_error = eq.evaluation.leader_standard_error;
  p.exact = eq.evaluation.exact;
  p.evaluation = to_string(eq.evaluation.method);
  if (const CceGapPoint* gap = eq.cce_gap()) {
    p.nashconv_mean = p.nashconv_sum = std::numeric_limits<double>::quiet_NaN();
    p.cce_gap = *gap;
    p.certificate = gap->certificate;
  } else {
    const NashConvPoint& nc = eq.learning.nashconv.back();
    p.nashconv_mean = nc.mean_per_user;
    p.nashconv_sum = nc.sum_over_users;
    p.nashconv_method = nc.method;
    p.certificate = nc.certificate;
  }
  p.iterations = eq.learning.iterations;
  p.converged = eq.learning.converged;
  p.warm_start_from = warm_from;
  if (!eq.checks.empty()) p.feasible = feasible(eq.checks), p.checks = eq.checks;
  return p;
}

/// The best point's equilibrium from the one process that solved it (`holder`) to every
/// process: its learning and evaluation, bit for bit (its prices are the grid point's, set by
/// the caller).
void share_best_equilibrium(const ProcessGroup& group, bool holder, StorageEquilibrium& best) {
  PacketWriter out;
  if (holder) pack(out, best.learning), pack(out, best.evaluation);
  const std::vector<std::vector<std::byte>> packets = exchange_packets(group, out.bytes());
  int holders = 0;
  for (const std::vector<std::byte>& packet : packets) {
    if (packet.empty()) continue;
    ++holders;
    if (holder) continue;
    PacketReader in(packet);
    best = {};
    unpack(in, best.learning), unpack(in, best.evaluation);
    SMG_CHECK(in.done(), "the best equilibrium's packet was not read whole");
  }
  SMG_CHECK_EQ(holders, 1);
}

/// Is grid point a better than b (higher U; ties to the first in grid order)?
bool better(const std::vector<StoragePricingPoint>& grid, std::size_t a, std::size_t b) {
  return grid[a].leader_payoff > grid[b].leader_payoff || (grid[a].leader_payoff == grid[b].leader_payoff && a < b);
}

/// The search keeps every α row's latest equilibrium (the warm start of its next point) and the
/// best point's, and a journal packs all of them again at each save (and holds the resumed
/// state): refused before the first point when that would not fit, naming the grid's α.
void require_search_memory(const Scenario& scenario, const PricingGrid& grid, const StoragePricingJournal& journal) {
  Scenario at = scenario;
  at.pricing.alpha = grid.alpha.front(), at.pricing.beta = grid.beta.front();
  const StorageGame game(at);  // every point's game has this shape
  const long double equilibrium = (static_cast<long double>(game.probabilities()) +
                                   static_cast<long double>(game.classes()) * game.stages() * game.levels()) *
                                  sizeof(double);
  const auto kept = static_cast<long double>(grid.alpha.size() + 1);
  const long double bytes = kept * equilibrium * (journal.save ? 2 : 1) + static_cast<long double>(journal.resume.size());
  require_memory(bytes,
                 fmt::format("the pricing search's {} row equilibria of {} action probabilities each{}",
                             grid.alpha.size() + 1, game.probabilities(), journal.save ? " (and their journal)" : ""),
                 "pricing.grid.alpha",
                 "use fewer α values (each row keeps its latest equilibrium) or fewer distinct users (classes)");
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

std::vector<ConstraintCheck> storage_constraint_checks(const Scenario& scenario, const StorageGame& game,
                                                       const ProfileEvaluation& evaluation,
                                                       const StoragePricingOptions& options) {
  std::vector<double> counts;  // users per class
  for (std::size_t i = 0; i < game.classes(); ++i) counts.push_back(game.weight(i));
  double top = 0;  // the largest expected price of a reachable stage game
  for (const StageExpectation& s : evaluation.stages)
    if (s.probability > 0) top = std::max(top, s.price);
  return check_constraints(options.constraints, demand_response_indicators(evaluation, game.stages(), counts), top,
                           options.constraints.needs_profiles()
                               ? group_bills(scenario.users, game.user_classes(), evaluation.bills)
                               : std::vector<GroupBill>{},
                           options.flat_bills);
}

StorageEquilibrium solve_storage_equilibrium(const Scenario& scenario, const PricingRule& pricing,
                                             const StoragePricingOptions& options, const StorageLearning* warm) {
  if (!scenario.leader)
    throw Error("leader", "is missing; pricing needs the leader's costs ([leader] unit_cost, penalty, target)");
  SMG_CHECK(options.learning.nashconv_tolerance.has_value(), "the pricing search stops at a tolerance");
  const StorageGame game = storage_game_at(scenario, pricing);
  MirrorDescentOptions omd = options.mirror_descent;
  omd.nashconv_tolerance = options.learning.nashconv_tolerance;
  omd.nashconv_options = options.learning.nashconv_options;
  NoRegretOptions cce = options.no_regret;  // the tolerance and class apply to the CCE gap
  cce.cce_gap = true;
  cce.cce_gap_tolerance = options.learning.nashconv_tolerance;
  cce.cce_gap_options = options.learning.nashconv_options;
  const std::unique_ptr<StorageSolver> solver = make_storage_solver({options.algorithm, options.learning, omd, cce});
  const StorageStart start = warm ? StorageStart::from(*warm, options.warm_step_offset) : StorageStart{};
  StorageEquilibrium eq{pricing, solver->learn(game, start), {}, {}, {}};
  eq.evaluation = evaluate_profile(game, eq.learning.policy, options.evaluation);
  if (options.constraints.any()) eq.checks = storage_constraint_checks(scenario, game, eq.evaluation, options);
  return eq;
}

StoragePricingResult search_storage_pricing(const Scenario& scenario, const PricingGrid& grid,
                                            const StoragePricingOptions& options, const StoragePricingProgress& progress,
                                            const StoragePricingJournal& journal) {
  const auto start = std::chrono::steady_clock::now();
  require_pricing_inputs(scenario, grid);
  if (!options.learning.nashconv_tolerance)
    throw SettingsError("nashconv_tolerance", "is needed: the pricing search stops each point at a NashConv tolerance");

  require_search_memory(scenario, grid, journal);

  const std::size_t A = grid.alpha.size(), B = grid.beta.size(), points = A * B;
  StoragePricingResult r;
  r.options = options;
  r.options.learning.progress = {};
  r.grid.resize(points);
  std::size_t solved = 0;
  // The best (feasible) point so far; the point whose equilibrium r.best holds; the best of all points.
  std::optional<std::size_t> best, held, best_any;
  auto rule_at = [&](std::size_t ia, std::size_t ib) {
    PricingRule rule = scenario.pricing;
    rule.alpha = grid.alpha[ia];
    rule.beta = grid.beta[ib];
    return rule;
  };
  // Records a solved point, and keeps its equilibrium `eq` when it is the best and was solved here.
  auto record = [&](std::size_t index, const StoragePricingPoint& point, const StorageEquilibrium* eq) {
    r.grid[index] = point;
    r.iterations += point.iterations;
    ++solved;
    if (!best_any || better(r.grid, index, *best_any)) best_any = index;
    if (point.feasible.value_or(true) && (!best || better(r.grid, index, *best))) {
      best = index;
      if (eq) r.best = *eq, held = index;
    }
  };

  // The latest equilibrium of every α row: the warm start of its next point.
  std::vector<StorageEquilibrium> row(A);
  const ProcessGroup& group = processes();
  const int processes_count = group.size();

  // The journal: the search's steps are column 0's points, then the later columns.
  const std::size_t steps = A + B - 1;
  std::size_t resumed = 0;  // steps done before this run
  const auto state_of = [&](std::size_t step) {
    PacketWriter out;
    out.put(kJournalFormat), out.put(grid.alpha), out.put(grid.beta), out.put(options.warm_start);
    out.put(options.learning.iterations), out.put(*options.learning.nashconv_tolerance), out.put(options.algorithm);
    out.put(options.no_regret.averaging);
    out.put(step), out.put(solved), out.put(r.iterations), out.put(best), out.put(best_any);
    for (const StoragePricingPoint& p : r.grid) pack(out, p);
    if (best) pack(out, r.best.learning), pack(out, r.best.evaluation);
    for (const StorageEquilibrium& eq : row) out.put(eq.learning.policy.probability), out.put(eq.learning.beliefs);
    return out;
  };
  const auto resume_state = [&](std::span<const std::byte> state) {
    PacketReader in(state);
    std::uint64_t format = 0;
    PricingGrid saved;
    bool warm_start = false;
    std::int64_t iterations = 0;
    double tolerance = 0;
    StorageAlgorithm algorithm{};
    in.get(format);
    if (format != kJournalFormat)
      throw Error("resume", "the journal is not one of this version of smg's pricing searches; start the run again");
    in.get(saved.alpha), in.get(saved.beta), in.get(warm_start), in.get(iterations), in.get(tolerance);
    CceAveraging averaging{};
    in.get(algorithm), in.get(averaging);
    if (saved.alpha != grid.alpha || saved.beta != grid.beta || warm_start != options.warm_start ||
        iterations != options.learning.iterations || tolerance != *options.learning.nashconv_tolerance ||
        algorithm != options.algorithm || averaging != options.no_regret.averaging)
      throw Error("resume",
                  fmt::format("the journal is of another search ({} × {} grid, {} iterations, NashConv ≤ {:g}, "
                              "{} starts); resume with the grid and options it was started with",
                              saved.alpha.size(), saved.beta.size(), iterations, tolerance, warm_start ? "warm" : "cold"));
    in.get(resumed), in.get(solved), in.get(r.iterations), in.get(best), in.get(best_any);
    for (StoragePricingPoint& p : r.grid) unpack(in, p);
    if (best) {
      unpack(in, r.best.learning), unpack(in, r.best.evaluation);
      r.best.pricing = rule_at(*best / B, *best % B);
      held = best;
    }
    for (StorageEquilibrium& eq : row) in.get(eq.learning.policy.probability), in.get(eq.learning.beliefs);
    SMG_CHECK(in.done() && resumed < steps, "a pricing journal of {} steps read with {} bytes left", resumed,
              journal.resume.size());
  };
  if (!journal.resume.empty()) {
    if (processes_count > 1)
      throw Error("resume", fmt::format("a run of {} processes cannot resume a journal (each held its own rows); "
                                        "resume it as one process, without mpirun",
                                        processes_count));
    try {
      resume_state(journal.resume);
    } catch (const InternalError&) {  // a packet cut short or altered
      throw Error("resume", "the journal is damaged (its state ends early or does not add up); start the run again");
    }
  }

  // Saves the state after `step` when the time since the last save is ten times what it took.
  SaveThrottle throttle;
  const auto save = [&](std::size_t step) {
    if (!journal.save || processes_count > 1 || step == steps || !throttle.due()) return;
    throttle.save([&] { journal.save(state_of(step).bytes(), solved, points); });
  };

  // Column 0, one point after the other: (0, 0) cold, then (i, 0) from (i − 1, 0); with several
  // processes each point's learning is shared among them (its classes dealt out).
  for (std::size_t ia = std::min(resumed, A); ia < A; ++ia) {
    const bool warm = options.warm_start && ia > 0;
    row[ia] = solve_storage_equilibrium(scenario, rule_at(ia, 0), options, warm ? &row[ia - 1].learning : nullptr);
    record(ia * B, summarise(row[ia], warm ? std::optional<std::size_t>((ia - 1) * B) : std::nullopt), &row[ia]);
    if (progress) progress(solved, points, r.grid[best.value_or(*best_any)]);
    save(ia + 1);
  }
  // Then column by column, the rows in parallel: (i, j) from (i, j − 1). With several processes
  // the rows are dealt out (docs/parallel.md): each process solves its rows' chains alone and
  // the points' summaries are exchanged after every column, so that every process records
  // the whole grid in grid order, as one process does.
  const ProcessPart mine = process_part(static_cast<std::int64_t>(A), group.rank(), processes_count);
  const auto first = static_cast<std::size_t>(mine.first), last = first + static_cast<std::size_t>(mine.count);
  if (processes_count > 1 && B > 1)
    for (std::size_t ia = 0; ia < A; ++ia)
      if (ia < first || ia >= last) row[ia] = {};  // another process's row from here on
  const auto from_left = [&](std::size_t index) {
    return options.warm_start ? std::optional<std::size_t>(index - 1) : std::nullopt;
  };
  for (std::size_t ib = resumed >= A ? resumed - A + 1 : 1; ib < B; ++ib) {
    {
      const ProcessesApart apart;
      parallel_for(mine.first, mine.first + mine.count, mine.count > 1, Schedule::Dynamic, [&](std::int64_t i) {
        const auto ia = static_cast<std::size_t>(i);
        const StorageEquilibrium* from = options.warm_start ? &row[ia] : nullptr;
        StorageEquilibrium eq =
            solve_storage_equilibrium(scenario, rule_at(ia, ib), options, from ? &from->learning : nullptr);
        row[ia] = std::move(eq);
      });
    }
    // Every process's points of the column, in row order (with one process: its own, as packed).
    PacketWriter out;
    for (std::size_t ia = first; ia < last; ++ia) pack(out, summarise(row[ia], from_left(ia * B + ib)));
    const std::vector<std::vector<std::byte>> packets = exchange_packets(group, out.bytes());
    for (int p = 0; p < processes_count; ++p) {
      const ProcessPart part = process_part(static_cast<std::int64_t>(A), p, processes_count);
      PacketReader in(packets[static_cast<std::size_t>(p)]);
      for (auto ia = static_cast<std::size_t>(part.first); ia < static_cast<std::size_t>(part.first + part.count);
           ++ia) {
        StoragePricingPoint point;
        unpack(in, point);
        record(ia * B + ib, point, p == group.rank() ? &row[ia] : nullptr);
      }
      SMG_CHECK(in.done(), "process {}'s points of column {} were not read whole", p, ib);
    }
    if (progress) progress(solved, points, r.grid[best.value_or(*best_any)]);
    save(A + ib);
  }
  SMG_CHECK_EQ(solved, points);
  if (!best) {  // the point that misses the constraints by the least (relative)
    std::size_t nearest = 0;
    ConstraintMiss least{std::numeric_limits<double>::infinity(), ""};
    for (std::size_t k = 0; k < points; ++k)
      if (const ConstraintMiss m = largest_miss(r.grid[k].checks); m.by < least.by) nearest = k, least = m;
    throw Error("constraints",
                fmt::format("no point of the {} × {} grid satisfies them; the nearest, (α, β) = ({:g}, {:g}), misses "
                            "by {:.3g} % ({}); relax the constraints or search other prices",
                            A, B, r.grid[nearest].alpha, r.grid[nearest].beta, 100 * least.by, least.what));
  }
  r.best_index = *best;
  if (options.constraints.any()) {
    r.unconstrained_best_index = *best_any;
    for (const ConstraintCheck& c : r.grid[*best_any].checks)  // those that keep the answer from the best of all
      if (!c.holds) r.binding.push_back(c.name);
  }
  if (processes_count > 1 && *best % B != 0) {  // solved by one process (column 0: by all together)
    share_best_equilibrium(group, held == best, r.best);
    r.best.pricing = rule_at(*best / B, *best % B);
  }
  r.best.checks = r.grid[*best].checks;  // as the process that solved it, and a resumed search, have them
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace smg
