#include "smg/storage_game/monte_carlo_evaluation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <span>
#include <vector>

#include "smg/storage_game/stage_kernel.hpp"
#include "smg/util/error.hpp"
#include "smg/util/parallel_for.hpp"
#include "smg/util/process_group.hpp"
#include "smg/util/random.hpp"

namespace smg {

int sample_level(const std::vector<double>& distribution, double u) {
  double cumulative = 0;
  int last = 0;
  for (std::size_t l = 0; l < distribution.size(); ++l) {
    if (distribution[l] <= 0) continue;
    last = static_cast<int>(l);
    cumulative += distribution[l];
    if (u < cumulative) return last;
  }
  return last;  // u within rounding of 1
}

void sample_path(const RenewableChain& chain, Rng& rng, std::vector<double>& row, int* levels) {
  const int L = chain.levels();
  row.resize(static_cast<std::size_t>(L));
  int l = sample_level(chain.initial(), rng.uniform01());
  for (int t = 0; t < chain.stages(); ++t) {
    if (t > 0) {
      for (int to = 0; to < L; ++to) row[static_cast<std::size_t>(to)] = chain.transition(t - 1, l, to);
      l = sample_level(row, rng.uniform01());
    }
    levels[t] = l;
  }
}

namespace {

/// x + w·y for each of the sales totals.
SalesTotals plus(const SalesTotals& x, const SalesTotals& y, double w = 1) {
  return {x.revenue + w * y.revenue, x.surplus + w * y.surplus, x.controllable + w * y.controllable,
          x.spread + w * y.spread};
}

/// Sums over the paths of one block (or of all blocks so far): Σx and Σx² of every class's value and bill, of U, of
/// the users' mean value and of the sales, and per stage game (t, l) the visits, Σ E[D | path] and
/// Σ E[P | path].
struct PathSums {
  std::vector<double> value, value2, bill, bill2, stage_count, stage_demand, stage_price;
  double leader = 0, leader2 = 0, mean = 0, mean2 = 0;
  SalesTotals sales, sales2;
  std::int64_t paths = 0;

  PathSums(std::size_t classes, std::size_t stage_games)
      : value(classes),
        value2(classes),
        bill(classes),
        bill2(classes),
        stage_count(stage_games),
        stage_demand(stage_games),
        stage_price(stage_games) {}

  void add(const PathSums& o) {
    for (std::size_t i = 0; i < value.size(); ++i)
      value[i] += o.value[i], value2[i] += o.value2[i], bill[i] += o.bill[i], bill2[i] += o.bill2[i];
    for (std::size_t s = 0; s < stage_count.size(); ++s)
      stage_count[s] += o.stage_count[s], stage_demand[s] += o.stage_demand[s], stage_price[s] += o.stage_price[s];
    leader += o.leader, leader2 += o.leader2, mean += o.mean, mean2 += o.mean2, paths += o.paths;
    sales = plus(sales, o.sales), sales2 = plus(sales2, o.sales2);
  }

  /// Every number, in a fixed order, for the exchange between processes (read by `read`).
  std::size_t size() const { return 4 * value.size() + 3 * stage_count.size() + 4 + 8 + 1; }
  void write(double* x) const {
    for (const std::vector<double>* v : {&value, &value2, &bill, &bill2, &stage_count, &stage_demand, &stage_price})
      x = std::copy(v->begin(), v->end(), x);
    for (double y : {leader, leader2, mean, mean2, sales.revenue, sales.surplus, sales.controllable, sales.spread,
                     sales2.revenue, sales2.surplus, sales2.controllable, sales2.spread, static_cast<double>(paths)})
      *x++ = y;
  }
  void read(const double* x) {
    for (std::vector<double>* v : {&value, &value2, &bill, &bill2, &stage_count, &stage_demand, &stage_price})
      std::copy(x, x + v->size(), v->begin()), x += v->size();
    for (double* y : {&leader, &leader2, &mean, &mean2, &sales.revenue, &sales.surplus, &sales.controllable,
                      &sales.spread, &sales2.revenue, &sales2.surplus, &sales2.controllable, &sales2.spread})
      *y = *x++;
    paths = static_cast<std::int64_t>(*x);
  }
};

/// The sums of the blocks of a batch computed by every process (each a contiguous part of the
/// blocks, `mine` its first), to every process: what one process would have computed alone.
void share_batch(std::vector<PathSums>& sums, std::int64_t mine, std::int64_t count) {
  const ProcessGroup& group = processes();
  if (group.size() == 1) return;
  const std::size_t each = sums.front().size();
  std::vector<double> numbers(sums.size() * each);
  for (std::int64_t b = mine; b < mine + count; ++b)
    sums[static_cast<std::size_t>(b)].write(numbers.data() + static_cast<std::size_t>(b) * each);
  std::vector<std::size_t> counts;
  for (int r = 0; r < group.size(); ++r) {
    const auto [first, blocks] = process_part(static_cast<std::int64_t>(sums.size()), r, group.size());
    counts.push_back(static_cast<std::size_t>(blocks) * each);
  }
  group.all_gather(std::span<const double>(numbers.data() + static_cast<std::size_t>(mine) * each,
                                           static_cast<std::size_t>(count) * each),
                   counts, numbers);
  for (std::size_t b = 0; b < sums.size(); ++b) sums[b].read(numbers.data() + b * each);
}

/// `paths` renewable paths of one block, drawn from `rng`, with every class's exact storage distribution along each.
void sample_block(const StorageGame& game, const Policy& policy, std::int64_t paths, Rng& rng, PathSums& out) {
  const std::size_t n = game.classes();
  const int T = game.stages(), L = game.levels();
  const double users = static_cast<double>(game.users());
  std::vector<double> mu(game.level_entries()), next(game.level_entries()), path_value(n), path_bill(n), row(L);
  std::vector<detail::UserMoments> moments(n);
  for (std::int64_t k = 0; k < paths; ++k) {
    std::fill(mu.begin(), mu.end(), 0.0);
    for (std::size_t i = 0; i < n; ++i) mu[game.level_index(i, game.initial_storage(i))] = 1;
    std::fill(path_value.begin(), path_value.end(), 0.0);
    std::fill(path_bill.begin(), path_bill.end(), 0.0);
    double leader = 0;
    SalesTotals sales;
    int l = sample_level(game.chain().initial(), rng.uniform01());
    for (int t = 0; t < T; ++t) {
      if (t > 0) {
        for (int to = 0; to < L; ++to) row[static_cast<std::size_t>(to)] = game.chain().transition(t - 1, l, to);
        l = sample_level(row, rng.uniform01());
      }
      const double a = game.slope(t, l), b = game.intercept(t, l);
      std::fill(next.begin(), next.end(), 0.0);
      double total = 0, variance = 0;
      for (std::size_t i = 0; i < n; ++i) {
        moments[i] = {};
        const std::size_t base = game.level_index(i, 0);
        detail::user_stage(game, policy, i, t, l, mu.data() + base, next.data() + base, moments[i]);
        const double w = game.weight(i);
        total += w * moments[i].demand;
        variance += w * (moments[i].demand2 - moments[i].demand * moments[i].demand);
      }
      for (std::size_t i = 0; i < n; ++i) {
        const double payment = detail::expected_payment(moments[i], total - moments[i].demand, a, b);
        path_value[i] += moments[i].utility - payment;
        path_bill[i] += payment;
      }
      detail::add_sales(sales, 1, total, variance, a, b, game.energy(t, l));
      if (game.leader())
        leader += expected_stage_leader_payoff(*game.leader(), total, variance, a, b, game.energy(t, l));
      const std::size_t s = static_cast<std::size_t>(t * L + l);
      out.stage_count[s] += 1;
      out.stage_demand[s] += total;
      out.stage_price[s] += a * total + b;
      mu.swap(next);
    }
    double mean = 0;
    for (std::size_t i = 0; i < n; ++i) {
      out.value[i] += path_value[i], out.value2[i] += path_value[i] * path_value[i];
      out.bill[i] += path_bill[i], out.bill2[i] += path_bill[i] * path_bill[i];
      mean += game.weight(i) * path_value[i];
    }
    mean /= users;
    out.mean += mean, out.mean2 += mean * mean;
    out.leader += leader, out.leader2 += leader * leader;
    out.sales = plus(out.sales, sales);
    out.sales2 = plus(out.sales2, {sales.revenue * sales.revenue, sales.surplus * sales.surplus,
                                   sales.controllable * sales.controllable, sales.spread * sales.spread});
    out.paths += 1;
  }
}

/// sample_block on a window of the game (a process's classes, StorageGame::window): each class's
/// moments along a path are its window's; the totals over classes at each stage and the users'
/// mean value continue the processes before in rank order (in_rank_order), so every number has
/// the bits of sample_block on the whole game. A collective per path.
void sample_window_block(const StorageGame& game, const Policy& policy, std::int64_t paths, Rng& rng,
                         PathSums& out) {
  const std::size_t n = game.classes();
  const int T = game.stages(), L = game.levels();
  const auto Tz = static_cast<std::size_t>(T);
  const double users = static_cast<double>(game.whole_users());
  std::vector<int> path(Tz);
  std::vector<double> row(static_cast<std::size_t>(L)), path_value(n), path_bill(n), totals(2 * Tz), mean(1);
  std::vector<detail::UserMoments> moments(n * Tz);
  struct Scratch {
    std::vector<double> mu, next;
  };
  for (std::int64_t k = 0; k < paths; ++k) {
    sample_path(game.chain(), rng, row, path.data());
    parallel_for_with<Scratch>(0, static_cast<std::int64_t>(n), static_cast<std::int64_t>(n) >= kParallelUsers,
                               Schedule::Static, [&](Scratch& scratch, std::int64_t ii) {
                                 const auto i = static_cast<std::size_t>(ii);
                                 const auto B = static_cast<std::size_t>(game.storage_levels(i));
                                 scratch.mu.assign(B, 0.0);
                                 scratch.next.resize(B);
                                 scratch.mu[static_cast<std::size_t>(game.initial_storage(i))] = 1;
                                 for (int t = 0; t < T; ++t) {
                                   detail::UserMoments& m = moments[i * Tz + static_cast<std::size_t>(t)];
                                   m = {};
                                   std::fill(scratch.next.begin(), scratch.next.end(), 0.0);
                                   detail::user_stage(game, policy, i, t, path[static_cast<std::size_t>(t)],
                                                      scratch.mu.data(), scratch.next.data(), m);
                                   scratch.mu.swap(scratch.next);
                                 }
                               });
    std::fill(totals.begin(), totals.end(), 0.0);
    in_rank_order(processes(), totals, [&](std::span<double> x) {
      for (std::size_t t = 0; t < Tz; ++t)
        for (std::size_t i = 0; i < n; ++i) {
          const detail::UserMoments& m = moments[i * Tz + t];
          const double w = game.weight(i);
          x[t] += w * m.demand;
          x[Tz + t] += w * (m.demand2 - m.demand * m.demand);
        }
    });
    std::fill(path_value.begin(), path_value.end(), 0.0);
    std::fill(path_bill.begin(), path_bill.end(), 0.0);
    double leader = 0;
    SalesTotals sales;
    for (int t = 0; t < T; ++t) {
      const std::size_t tt = static_cast<std::size_t>(t);
      const int lt = path[tt];
      const double a = game.slope(t, lt), b = game.intercept(t, lt);
      const double total = totals[tt], variance = totals[Tz + tt];
      for (std::size_t i = 0; i < n; ++i) {
        const detail::UserMoments& m = moments[i * Tz + tt];
        const double payment = detail::expected_payment(m, total - m.demand, a, b);
        path_value[i] += m.utility - payment;
        path_bill[i] += payment;
      }
      detail::add_sales(sales, 1, total, variance, a, b, game.energy(t, lt));
      if (game.leader())
        leader += expected_stage_leader_payoff(*game.leader(), total, variance, a, b, game.energy(t, lt));
      const std::size_t s = static_cast<std::size_t>(t * L + lt);
      out.stage_count[s] += 1;
      out.stage_demand[s] += total;
      out.stage_price[s] += a * total + b;
    }
    mean[0] = 0;
    in_rank_order(processes(), mean, [&](std::span<double> x) {
      for (std::size_t i = 0; i < n; ++i) x[0] += game.weight(i) * path_value[i];
    });
    for (std::size_t i = 0; i < n; ++i) {
      out.value[i] += path_value[i], out.value2[i] += path_value[i] * path_value[i];
      out.bill[i] += path_bill[i], out.bill2[i] += path_bill[i] * path_bill[i];
    }
    const double mean_value = mean[0] / users;
    out.mean += mean_value, out.mean2 += mean_value * mean_value;
    out.leader += leader, out.leader2 += leader * leader;
    out.sales = plus(out.sales, sales);
    out.sales2 = plus(out.sales2, {sales.revenue * sales.revenue, sales.surplus * sales.surplus,
                                   sales.controllable * sales.controllable, sales.spread * sales.spread});
    out.paths += 1;
  }
}

/// Standard error of the mean of N paths from Σx and Σx².
double standard_error(double sum, double sum2, double N) {
  const double mean = sum / N;
  return std::sqrt(std::max(0.0, (sum2 / N - mean * mean)) * N / (N - 1) / N);
}

/// The chosen count's stopping rule: se ≤ target·|mean| for U (if any) and the users' mean value.
bool precise_enough(const StorageGame& game, const PathSums& s, double target) {
  const double N = static_cast<double>(s.paths);
  const auto ok = [&](double sum, double sum2) { return standard_error(sum, sum2, N) <= target * std::abs(sum / N); };
  return ok(s.mean, s.mean2) && (!game.leader() || ok(s.leader, s.leader2));
}

}  // namespace

ProfileEvaluation evaluate_monte_carlo(const StorageGame& game, const Policy& policy, std::int64_t samples,
                                       std::uint64_t seed) {
  EvaluationOptions options;
  options.samples = samples;
  options.seed = seed;
  if (samples < 2)
    throw SettingsError("samples",
                        fmt::format("value {} is not allowed, Monte Carlo needs at least 2 samples", samples));
  return evaluate_monte_carlo(game, policy, options);
}

ProfileEvaluation evaluate_monte_carlo(const StorageGame& game, const Policy& policy,
                                       const EvaluationOptions& options) {
  options.validate();
  SMG_CHECK(policy.probability.size() == game.probabilities(), "policy size {} vs {}", policy.probability.size(),
            game.probabilities());
  const auto start = std::chrono::steady_clock::now();
  const std::size_t n = game.classes();
  const int T = game.stages(), L = game.levels();
  const std::size_t stage_games = static_cast<std::size_t>(T * L);
  const bool chosen = options.samples == 0;
  const std::int64_t limit = chosen ? options.max_samples : options.samples;
  PathSums total(n, stage_games);
  bool reached = false;
  // Batches of blocks (in parallel, sums per block: memory for a batch, not for every block); the sums are
  // added in block order after each batch.
  constexpr std::int64_t batch_blocks = kMonteCarloBatch / kMonteCarloBlock;
  std::int64_t next_block = 0;
  while (total.paths < limit && !reached) {
    const std::int64_t first = next_block;
    const std::int64_t blocks = std::min(batch_blocks, (limit - total.paths + kMonteCarloBlock - 1) / kMonteCarloBlock);
    std::vector<PathSums> sums(static_cast<std::size_t>(blocks), PathSums(n, stage_games));
    if (game.is_window()) {  // every process every block, along each path its classes
      for (std::int64_t b = 0; b < blocks; ++b) {
        const std::int64_t block = first + b;
        const std::int64_t paths = std::min(kMonteCarloBlock, limit - block * kMonteCarloBlock);
        Rng rng(stream_seed(options.seed, static_cast<std::uint64_t>(block)));
        sample_window_block(game, policy, paths, rng, sums[static_cast<std::size_t>(b)]);
      }
    } else {
      // A run of several processes deals the batch's blocks out (each block its own stream).
      const auto [mine, count] = process_part(blocks, processes().rank(), processes().size());
      parallel_for(mine, mine + count, count > 1, Schedule::Dynamic, [&](std::int64_t b) {
        const std::int64_t block = first + b;
        const std::int64_t paths = std::min(kMonteCarloBlock, limit - block * kMonteCarloBlock);
        Rng rng(stream_seed(options.seed, static_cast<std::uint64_t>(block)));
        sample_block(game, policy, paths, rng, sums[static_cast<std::size_t>(b)]);
      });
      share_batch(sums, mine, count);
    }
    for (const PathSums& s : sums) total.add(s);
    next_block += blocks;
    if (chosen) reached = precise_enough(game, total, options.relative_error);
  }
  const double N = static_cast<double>(total.paths);
  ProfileEvaluation e;
  e.method = EvaluationMethod::MonteCarlo;
  e.exact = false;
  e.nodes = static_cast<std::uint64_t>(total.paths);
  e.sampling = {chosen, chosen ? options.relative_error : 0.0, chosen ? options.max_samples : 0, reached};
  for (std::size_t i = 0; i < n; ++i) {
    e.values.push_back(total.value[i] / N);
    e.value_standard_errors.push_back(standard_error(total.value[i], total.value2[i], N));
    e.bills.push_back(total.bill[i] / N);
    e.bill_standard_errors.push_back(standard_error(total.bill[i], total.bill2[i], N));
  }
  if (game.leader()) {
    e.leader_payoff = total.leader / N;
    e.leader_standard_error = standard_error(total.leader, total.leader2, N);
  }
  const SalesTotals& x = total.sales;
  const SalesTotals& x2 = total.sales2;
  e.sales = plus({}, x, 1 / N);
  e.sales_standard_errors =
      SalesTotals{standard_error(x.revenue, x2.revenue, N), standard_error(x.surplus, x2.surplus, N),
                  standard_error(x.controllable, x2.controllable, N), standard_error(x.spread, x2.spread, N)};
  const std::vector<double> reach = game.chain().reach_probabilities();
  for (int t = 0; t < T; ++t)
    for (int l = 0; l < L; ++l) {
      const std::size_t s = static_cast<std::size_t>(t * L + l);
      const double c = total.stage_count[s];
      e.stages.push_back({t, l, game.energy(t, l), reach[s], c > 0 ? total.stage_demand[s] / c : 0.0,
                          c > 0 ? total.stage_price[s] / c : game.intercept(t, l)});
    }
  e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return e;
}

}  // namespace smg
