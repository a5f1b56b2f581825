#include "smg/demand_game/potential_maximiser.hpp"

#include <algorithm>
#include <bit>
#include <map>
#include <numeric>

#include <boost/sort/spreadsort/float_sort.hpp>

#include "smg/util/error.hpp"

namespace smg {
namespace {

// A bracket of unit values holding at most this many units is listed and ranked directly.
constexpr std::int64_t kListedUnits = 64;
// Classes with more levels than this are wide: their counts are bounded by prefix sums.
constexpr std::int32_t kWideClass = 16;
// A band whose exact count costs at most this many steps is counted exactly in bounds.
constexpr double kExactBandSteps = 32;

// The end of the prefix th[from, to) of users whose unit q (shift = a·q) is worth more than y
// (at least y if Inclusive): the predicate is monotone in θ.
template <bool Inclusive>
std::size_t worth_prefix(const double* th, std::size_t from, std::size_t to, double shift, double y) {
  return static_cast<std::size_t>(std::partition_point(th + from, th + to,
                                                       [&](double theta) {
                                                         const double v = theta - shift;
                                                         return Inclusive ? v >= y : v > y;
                                                       }) -
                                  th);
}

}  // namespace

PotentialMaximiser::PotentialMaximiser(const Population& users)
    : PotentialMaximiser(users, one_process(), {0, static_cast<std::int64_t>(users.size())}) {}

PotentialMaximiser::PotentialMaximiser(const Population& users, const ProcessGroup& group, ProcessPart part)
    : users_(users), group_(&group), first_(part.first), last_(part.first + part.count) {
  SMG_CHECK(first_ >= 0 && first_ <= last_ && last_ <= static_cast<std::int64_t>(users.size()),
            "users {}..{} of {}", first_, last_, users.size());
  // Classes of equal (dmin, dmax) in order of first appearance; consecutive users mostly
  // share their group's class.
  std::map<std::pair<std::int32_t, std::int32_t>, std::size_t> class_of;
  std::vector<std::size_t> sizes;
  const auto from = static_cast<std::size_t>(first_), to = static_cast<std::size_t>(last_);
  std::vector<std::uint32_t> user_class(to - from);
  std::pair<std::int32_t, std::int32_t> last_key{-1, -1};
  std::size_t last = 0;
  for (std::size_t i = from; i < to; ++i) {
    const auto key = std::pair{users.dmin[i], users.dmax[i]};
    if (key != last_key) {
      auto [it, inserted] = class_of.try_emplace(key, classes_.size());
      if (inserted) {
        classes_.push_back({key.first, key.second, {}, {}, 0, 0});
        sizes.push_back(0);
      }
      last_key = key;
      last = it->second;
    }
    user_class[i - from] = static_cast<std::uint32_t>(last);
    ++sizes[last];
    base_total_ += users.dmin[i];
    unit_count_ += users.dmax[i] - users.dmin[i];
  }
  for (std::size_t k = 0; k < classes_.size(); ++k) classes_[k].theta_descending = LargeBuffer<double>(sizes[k]);
  std::fill(sizes.begin(), sizes.end(), 0);
  for (std::size_t i = from; i < to; ++i) {
    const std::size_t k = user_class[i - from];
    classes_[k].theta_descending[sizes[k]++] = users.theta[i];
  }
  // A radix sort of the θ keys (Boost's spreadsort), ascending, then reversed.
  for (DemandClass& c : classes_) {
    boost::sort::spreadsort::float_sort(c.theta_descending.begin(), c.theta_descending.end());
    std::reverse(c.theta_descending.begin(), c.theta_descending.end());
    if (c.dmax - c.dmin <= kWideClass) continue;
    wide_ = true;
    c.theta_prefix.resize(c.theta_descending.size() + 1);
    long double sum = 0;
    for (std::size_t j = 0; j < c.theta_descending.size(); ++j) {
      const double theta = c.theta_descending[j];
      c.theta_prefix[j] = sum;
      sum += theta;
      c.theta_abs_sum += std::abs(theta);
      c.theta_abs_max = std::max(c.theta_abs_max, std::abs(theta));
    }
    c.theta_prefix.back() = sum;
  }
  if (group.size() > 1) {  // the totals over every process's users
    std::int64_t totals[3] = {base_total_, unit_count_, wide_ ? 1 : 0};
    group.sum(totals);
    base_total_ = totals[0];
    unit_count_ = totals[1];
    wide_ = totals[2] > 0;
  }
}

double PotentialMaximiser::least(double x) const {
  const std::size_t R = static_cast<std::size_t>(group_->size());
  if (R == 1) return x;
  std::vector<double> all(R);
  const std::vector<std::size_t> counts(R, 1);
  group_->all_gather(std::span(&x, 1), counts, all);
  double out = all[0];
  for (std::size_t r = 1; r < R; ++r) out = std::min(out, all[r]);
  return out;
}

std::vector<double> PotentialMaximiser::ranked_values(Slope s, double lo, double hi) const {
  std::vector<double> mine;
  for (const DemandClass& k : classes_) list_class(k, s, lo, hi, mine);
  const std::size_t R = static_cast<std::size_t>(group_->size());
  if (R > 1) {
    std::vector<std::int64_t> sizes(R, 0);
    sizes[static_cast<std::size_t>(group_->rank())] = static_cast<std::int64_t>(mine.size());
    group_->sum(sizes);
    std::vector<std::size_t> counts(sizes.begin(), sizes.end());
    std::vector<double> all(std::accumulate(counts.begin(), counts.end(), std::size_t{0}));
    group_->all_gather(mine, counts, all);
    mine = std::move(all);
  }
  std::sort(mine.begin(), mine.end(), std::greater<>());
  return mine;
}

template <bool Inclusive>
PotentialMaximiser::Split PotentialMaximiser::split_class(const DemandClass& c, Slope s, double y) {
  const std::int32_t lo = c.dmin, hi = c.dmax;
  const std::size_t m = c.theta_descending.size();
  const double* th = c.theta_descending.data();
  auto demand = [&](double theta) { return threshold_demand<Inclusive>(theta, lo, hi, s.a, s.inv_a, y); };
  const std::int32_t top = demand(th[0]);
  if (top == lo) return {lo, lo, m, m};
  const std::int32_t low = demand(th[m - 1]);
  // Users whose unit q is worth more than y form a prefix of the θ-descending order.
  const std::size_t p = top == low ? m : worth_prefix<Inclusive>(th, 0, m, s.a * static_cast<double>(top), y);
  const std::size_t q = top == low ? m : worth_prefix<Inclusive>(th, p, m, s.a * static_cast<double>(low + 1), y);
  return {top, low, p, q};
}

template <bool Inclusive>
void PotentialMaximiser::count_class(const DemandClass& c, Slope s, double y, Count& out) {
  const std::int32_t lo = c.dmin, hi = c.dmax;
  const std::size_t m = c.theta_descending.size();
  if (hi == lo || m == 0) return;
  const double* th = c.theta_descending.data();
  const double a = s.a;
  const auto [top, low, p, q] = split_class<Inclusive>(c, s, y);
  if (top == lo) return;
  out.units += static_cast<std::int64_t>(p) * (top - lo) + static_cast<std::int64_t>(m - q) * (low - lo);
  double least = th[p - 1] - a * static_cast<double>(top);
  if (low > lo) least = std::min(least, th[m - 1] - a * static_cast<double>(low));
  const std::size_t band = q - p;
  if (band > 0) {
    out.units += static_cast<std::int64_t>(band) * (low + 1 - lo);
    const std::int32_t levels = top - low - 2;  // levels low+2 .. top−1 split the band
    const double search = std::log2(static_cast<double>(band) + 1);
    if (static_cast<double>(levels) * search < static_cast<double>(band)) {
      least = std::min(least, th[q - 1] - a * static_cast<double>(low + 1));
      std::size_t end = q;
      for (std::int32_t level = low + 2; level < top && end > p; ++level) {
        end = worth_prefix<Inclusive>(th, p, end, a * static_cast<double>(level), y);
        out.units += static_cast<std::int64_t>(end - p);
        if (end > p) least = std::min(least, th[end - 1] - a * static_cast<double>(level));
      }
    } else {
      for (std::size_t j = p; j < q; ++j) {
        const std::int32_t d = threshold_demand<Inclusive>(th[j], lo, hi, a, s.inv_a, y);
        out.units += d - (low + 1);
        least = std::min(least, th[j] - a * static_cast<double>(d));
      }
    }
  }
  out.min_above = std::min(out.min_above, least);
}

template <bool Inclusive>
PotentialMaximiser::Count PotentialMaximiser::local_count(Slope s, double y) const {
  Count out;
  for (const DemandClass& c : classes_) count_class<Inclusive>(c, s, y, out);
  return out;
}

template <bool Inclusive>
PotentialMaximiser::Count PotentialMaximiser::count(Slope s, double y) const {
  Count out = local_count<Inclusive>(s, y);
  if (group_->size() == 1) return out;
  // One collective: the units summed, and each process's least value as its bits in its own
  // slot (the others add 0 there), so that the sum carries them exactly.
  const auto R = static_cast<std::size_t>(group_->size());
  std::vector<std::int64_t> v(R + 1, 0);
  v[0] = out.units;
  v[1 + static_cast<std::size_t>(group_->rank())] = std::bit_cast<std::int64_t>(out.min_above);
  group_->sum(v);
  out.units = v[0];
  out.min_above = std::bit_cast<double>(v[1]);
  for (std::size_t r = 1; r < R; ++r) out.min_above = std::min(out.min_above, std::bit_cast<double>(v[1 + r]));
  return out;
}

PotentialMaximiser::Bounds PotentialMaximiser::bound(Slope s, double y) const {
  Bounds out;
  for (const DemandClass& c : classes_) {
    const std::int32_t lo = c.dmin, hi = c.dmax;
    const std::size_t m = c.theta_descending.size();
    if (hi == lo || m == 0) continue;
    const auto [top, low, p, q] = split_class<false>(c, s, y);
    if (top == lo) continue;
    auto exact = [&] {
      Count k;
      count_class<false>(c, s, y, k);
      out.lower += k.units;
      out.upper += k.units;
    };
    const double band = static_cast<double>(q - p);
    const double levels = top - low - 2;
    if (c.theta_prefix.empty() || band == 0 || std::min(levels * std::log2(band + 1), band) <= kExactBandSteps) {
      exact();
      continue;
    }
    // Band user j demands d_j ∈ [low + 1, top − 1]. With r_j = (θ_j − y)/a, the exact count
    // (no rounding) is ⌈r_j⌉ − 1 ∈ [r_j − 1, r_j); θ − a·q is computed within
    // E = 2.01·2^−53·(|θ| + |a·q|), so d_j ∈ [r_j − 1 − E/a, r_j + E/a]. Σ r_j comes from the
    // prefix sums (long double: within 1e-9 of Σ|θ| for up to 10^9 users) plus one unit.
    const long double a = s.a, n = band;
    const long double r = (c.theta_prefix[q] - c.theta_prefix[p] - n * y) / a;
    const long double e = 1e-15L * (c.theta_abs_max / a + std::max(std::abs(lo), std::abs(hi)));
    const long double err = 1e-9L * (c.theta_abs_sum + n * std::abs(y)) / a + 1;
    const long double lower = std::max(r - n * (1 + e) - err, n * (low + 1));
    const long double upper = std::min(r + n * e + err, n * (top - 1));
    if (!(lower <= upper)) {  // NaN where a is too small for the bound to mean anything
      exact();
      continue;
    }
    const std::int64_t fixed = static_cast<std::int64_t>(p) * (top - lo) +
                               static_cast<std::int64_t>(m - q) * (low - lo) - static_cast<std::int64_t>(q - p) * lo;
    out.lower += fixed + static_cast<std::int64_t>(std::ceil(lower));
    out.upper += fixed + static_cast<std::int64_t>(std::floor(upper));
  }
  if (group_->size() > 1) {  // bounds of the sum over every process's users
    std::int64_t both[2] = {out.lower, out.upper};
    group_->sum(both);
    out = {both[0], both[1]};
  }
  return out;
}

template <class Line>
std::int64_t PotentialMaximiser::taken_units(Slope s, const Line& line) const {
  // Invariant: M > lo_m and M ≤ hi_m. g(m) = N(L(m)) − m falls by at least 1 per unit of
  // m, so g(m) = k > 0 also gives M ≤ m + k, and g(m) = k ≤ 0 gives M ≥ m + k.
  std::int64_t lo_m = 0, hi_m = unit_count_;  // the caller saw v_0 > L(0): M ≥ 1
  while (hi_m - lo_m > 1) {
    const std::int64_t mid = lo_m + (hi_m - lo_m) / 2;
    const Bounds n = bound(s, line(mid));
    if (n.lower > mid) {  // g(mid) > 0, g(mid) ≤ upper − mid
      lo_m = mid;
      hi_m = std::min(hi_m, n.upper);
    } else if (n.upper <= mid) {  // g(mid) ≤ 0, g(mid) ≥ lower − mid
      hi_m = mid;
      lo_m = std::max(lo_m, n.lower - 1);
    } else {
      const std::int64_t g = count<false>(s, line(mid)).units - mid;
      if (g > 0) {
        lo_m = mid;
        hi_m = std::min(hi_m, mid + g);
      } else {
        hi_m = mid;
        lo_m = std::max(lo_m, mid + g - 1);
      }
    }
  }
  return hi_m;
}

double PotentialMaximiser::unit_value_of_rank(Slope s, std::int64_t r, double lo, double hi, std::int64_t n_hi) const {
  std::int64_t n_lo = count<false>(s, lo).units;
  SMG_CHECK(n_lo >= r && r > n_hi, "rank {} is not in ({}, {}]", r, n_hi, n_lo);
  while (n_lo - n_hi > kListedUnits) {
    double mid = lo + (hi - lo) / 2;
    if (!(mid > lo && mid < hi)) mid = std::nextafter(lo, hi);
    if (!(mid < hi)) return hi;  // lo, hi adjacent: every unit in (lo, hi] is worth hi
    const std::int64_t n = count<false>(s, mid).units;
    if (n >= r) {
      lo = mid;
      n_lo = n;
    } else {
      hi = mid;
      n_hi = n;
    }
  }
  const std::vector<double> values = ranked_values(s, lo, hi);
  SMG_CHECK(static_cast<std::int64_t>(values.size()) == n_lo - n_hi, "{} units listed in a bracket of {}",
            values.size(), n_lo - n_hi);
  return values[static_cast<std::size_t>(r - n_hi - 1)];
}

void PotentialMaximiser::list_class(const DemandClass& c, Slope s, double lo_y, double hi_y, std::vector<double>& out) {
  const std::int32_t lo = c.dmin, hi = c.dmax;
  const std::size_t m = c.theta_descending.size();
  if (hi == lo || m == 0) return;
  const double* th = c.theta_descending.data();
  const double a = s.a;
  auto demand_at = [&](double theta, double y) { return threshold_demand<false>(theta, lo, hi, a, s.inv_a, y); };
  auto prefix = [&](std::int32_t q, double y) { return worth_prefix<false>(th, 0, m, a * static_cast<double>(q), y); };
  // User j has the units q ∈ (demand at hi_y, demand at lo_y] in the bracket.
  const std::int32_t top_lo = demand_at(th[0], lo_y);
  if (top_lo == lo) return;
  const std::int32_t low_hi = demand_at(th[m - 1], hi_y);
  // Users taking every unit at hi_y or none at lo_y have none in the bracket.
  const std::size_t from = demand_at(th[0], hi_y) == hi ? prefix(hi, hi_y) : 0;
  const std::size_t to = demand_at(th[m - 1], lo_y) == lo ? prefix(lo + 1, lo_y) : m;
  const double search = std::log2(static_cast<double>(m) + 1);
  if (static_cast<double>(top_lo - low_hi) * 2 * search < 2.0 * static_cast<double>(to - from)) {
    for (std::int32_t q = low_hi + 1; q <= top_lo; ++q) {
      const double shift = a * static_cast<double>(q);
      for (std::size_t j = prefix(q, hi_y), end = prefix(q, lo_y); j < end; ++j) out.push_back(th[j] - shift);
    }
  } else {
    for (std::size_t j = from; j < to; ++j)
      for (std::int32_t q = demand_at(th[j], hi_y) + 1, top_q = demand_at(th[j], lo_y); q <= top_q; ++q)
        out.push_back(th[j] - a * static_cast<double>(q));
  }
}

double PotentialMaximiser::operations(bool for_profile) const {
  double count = 0, bound = 0;
  for (const DemandClass& c : classes_) {
    if (c.dmax == c.dmin || c.theta_descending.empty()) continue;
    const auto m = static_cast<double>(c.theta_descending.size());
    const double search = std::log2(m + 1);
    const double exact = 2 * search + std::min((c.dmax - c.dmin) * search, m);
    count += exact;
    bound += c.theta_prefix.empty() ? exact : 2 * search;
  }
  const double steps = std::log2(static_cast<double>(unit_count_) + 2);
  double ops = wide_ ? steps * bound + 4 * count : steps * count;
  if (for_profile)
    ops += (std::log2(static_cast<double>(users_.size()) + 2) + 4) * count + static_cast<double>(last_ - first_);
  return -least(-ops);  // the largest process's
}

std::int64_t PotentialMaximiser::units_above(double a, double x) const { return count<false>({a, 1 / a}, x).units; }

PotentialMaximiser::Threshold PotentialMaximiser::threshold(StageCoefficients c, bool for_profile) const {
  const Slope s{c.a, 1 / c.a};
  Threshold result;
  result.a = s.a;
  result.inv_a = s.inv_a;
  result.cut = users_.size();
  result.total = base_total_;
  auto line = [&](std::int64_t m) { return c.b + c.a * static_cast<double>(base_total_ + m); };  // L(m)

  // Bisection on y with the invariant: L(N(lo)) ≥ lo and L(N(hi)) < hi. Then units
  // m < N(hi) are taken (v_m > hi > L(N(hi)) ≥ L(m)) and unit N(lo) is not
  // (v_{N(lo)} ≤ lo ≤ L(N(lo))), so N(hi) ≤ M ≤ N(lo).
  double lo = line(0);
  double hi = -std::numeric_limits<double>::infinity();
  for (const DemandClass& k : classes_)
    if (k.dmax > k.dmin && !k.theta_descending.empty())
      hi = std::max(hi, k.theta_descending[0] - c.a * static_cast<double>(k.dmin + 1));
  hi = -least(-hi);  // the best unit of every process's
  if (!(hi > lo)) return result;  // not even the best unit is worth taking: M = 0
  if (wide_) {
    const std::int64_t m = taken_units(s, line);
    result.total = base_total_ + m;
    if (!for_profile) return result;
    const Count at = count<false>(s, line(m));  // N(L(M)) ≤ M ≤ N(L(M − 1))
    result.tau = at.units == m ? at.min_above : unit_value_of_rank(s, m, line(m - 1), line(m), at.units);
    SMG_CHECK(std::isfinite(result.tau), "m = {}, τ = {}", m, result.tau);
    return split_ties(s, m, result);
  }
  std::int64_t n_lo = count<false>(s, lo).units, n_hi = 0;
  double least_above_hi = std::numeric_limits<double>::infinity();
  while (n_lo - n_hi > kListedUnits) {
    double mid = lo + (hi - lo) / 2;
    if (!(mid > lo && mid < hi)) mid = std::nextafter(lo, hi);
    if (!(mid < hi)) break;  // lo, hi adjacent: every unit in (lo, hi] is worth hi
    const Count n = count<false>(s, mid);
    if (line(n.units) >= mid) {
      lo = mid;
      n_lo = n.units;
    } else {
      hi = mid;
      n_hi = n.units;
      least_above_hi = n.min_above;
    }
  }
  std::int64_t m;
  if (n_lo - n_hi <= kListedUnits) {
    // Rank the units in (lo, hi]: v_{N(hi)+j} is the j-th largest of them.
    const std::vector<double> values = ranked_values(s, lo, hi);
    SMG_CHECK(static_cast<std::int64_t>(values.size()) == n_lo - n_hi, "{} units listed in a bracket of {}",
              values.size(), n_lo - n_hi);
    std::size_t j = 0;
    while (j < values.size() && values[j] > line(n_hi + static_cast<std::int64_t>(j))) ++j;
    m = n_hi + static_cast<std::int64_t>(j);
    result.tau = j > 0 ? values[j - 1] : least_above_hi;
  } else {
    // All n_lo − n_hi units in the bracket are worth hi; they are taken while hi > L(m).
    std::int64_t first = 0, last = n_lo - n_hi;  // first unit not taken, in [0, last]
    while (first < last) {
      const std::int64_t mid = first + (last - first) / 2;
      if (hi > line(n_hi + mid))
        first = mid + 1;
      else
        last = mid;
    }
    m = n_hi + first;
    result.tau = first > 0 ? hi : least_above_hi;
  }
  SMG_CHECK(m >= 1 && std::isfinite(result.tau), "m = {}, τ = {}", m, result.tau);
  result.total = base_total_ + m;
  if (!for_profile) return result;
  return split_ties(s, m, result);
}

PotentialMaximiser::Threshold PotentialMaximiser::split_ties(Slope s, std::int64_t m, Threshold result) const {
  // Units worth exactly τ: the lowest-index users take the m − N(τ) that are left.
  const std::int64_t above = count<false>(s, result.tau).units;
  const std::int64_t tied = count<true>(s, result.tau).units - above;
  std::int64_t left = m - above;
  SMG_CHECK(left >= 1 && left <= tied, "m = {}, {} units above τ, {} at τ", m, above, tied);
  if (left == tied) return result;  // the common case: every unit worth τ is taken
  // The first process whose users hold the left-th tied unit (in user order) places them.
  const auto R = static_cast<std::size_t>(group_->size()), me = static_cast<std::size_t>(group_->rank());
  std::vector<std::int64_t> tied_of(R, 0);
  tied_of[me] = local_count<true>(s, result.tau).units - local_count<false>(s, result.tau).units;
  if (R > 1) group_->sum(tied_of);
  std::size_t owner = 0;
  while (owner + 1 < R && tied_of[owner] < left) left -= tied_of[owner++];
  std::int64_t cut[2] = {0, 0};  // user, units: from the owner, 0 from the others
  if (owner == me) {
    const Threshold mine = split_ties_from(s, left, result);
    cut[0] = static_cast<std::int64_t>(mine.cut);
    cut[1] = mine.cut_units;
  }
  if (R > 1) group_->sum(cut);
  result.cut = static_cast<std::size_t>(cut[0]);
  result.cut_units = static_cast<std::int32_t>(cut[1]);
  return result;
}

PotentialMaximiser::Threshold PotentialMaximiser::split_ties_from(Slope s, std::int64_t left, Threshold result) const {
  for (auto i = static_cast<std::size_t>(first_); i < static_cast<std::size_t>(last_); ++i) {
    const double theta = users_.theta[i];
    const std::int32_t lo_d = users_.dmin[i], hi_d = users_.dmax[i];
    const std::int32_t at = threshold_demand<true>(theta, lo_d, hi_d, s.a, s.inv_a, result.tau) -
                            threshold_demand<false>(theta, lo_d, hi_d, s.a, s.inv_a, result.tau);
    if (at >= left) {
      result.cut = i;
      result.cut_units = static_cast<std::int32_t>(left);
      return result;
    }
    left -= at;
  }
  SMG_CHECK(false, "{} tied units not placed", left);
  return result;
}

std::int64_t PotentialMaximiser::profile(StageCoefficients c, std::span<std::int32_t> demands) const {
  SMG_CHECK(demands.size() == users_.size(), "profile has {} entries for {} users", demands.size(), users_.size());
  const Threshold t = threshold(c);
  for (std::size_t i = 0; i < demands.size(); ++i)
    demands[i] = t.demand(i, users_.theta[i], users_.dmin[i], users_.dmax[i]);
  return t.total;
}

}  // namespace smg
