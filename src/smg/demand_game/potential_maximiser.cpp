#include "smg/demand_game/potential_maximiser.hpp"

#include <algorithm>
#include <map>

#include <boost/sort/spreadsort/float_sort.hpp>

#include "smg/model/error.hpp"

namespace smg {
namespace {

// A bracket of unit values holding at most this many units is listed and ranked directly.
constexpr std::int64_t kListedUnits = 64;

}  // namespace

PotentialMaximiser::PotentialMaximiser(const Population& users) : users_(users) {
  // Classes of equal (dmin, dmax) in order of first appearance; consecutive users mostly
  // share their group's class.
  std::map<std::pair<std::int32_t, std::int32_t>, std::size_t> class_of;
  std::vector<std::size_t> sizes;
  std::vector<std::uint32_t> user_class(users.size());
  std::pair<std::int32_t, std::int32_t> last_key{-1, -1};
  std::size_t last = 0;
  for (std::size_t i = 0; i < users.size(); ++i) {
    const auto key = std::pair{users.dmin[i], users.dmax[i]};
    if (key != last_key) {
      auto [it, inserted] = class_of.try_emplace(key, classes_.size());
      if (inserted) {
        classes_.push_back({key.first, key.second, {}});
        sizes.push_back(0);
      }
      last_key = key;
      last = it->second;
    }
    user_class[i] = static_cast<std::uint32_t>(last);
    ++sizes[last];
    base_total_ += users.dmin[i];
    unit_count_ += users.dmax[i] - users.dmin[i];
  }
  for (std::size_t k = 0; k < classes_.size(); ++k) classes_[k].theta_descending = LargeBuffer<double>(sizes[k]);
  std::fill(sizes.begin(), sizes.end(), 0);
  for (std::size_t i = 0; i < users.size(); ++i) {
    const std::size_t k = user_class[i];
    classes_[k].theta_descending[sizes[k]++] = users.theta[i];
  }
  // A radix sort of the θ keys (Boost's spreadsort), ascending, then reversed.
  for (DemandClass& c : classes_) {
    boost::sort::spreadsort::float_sort(c.theta_descending.begin(), c.theta_descending.end());
    std::reverse(c.theta_descending.begin(), c.theta_descending.end());
  }
}

template <bool Inclusive>
void PotentialMaximiser::count_class(const DemandClass& c, Slope s, double y, Count& out) {
  const std::int32_t lo = c.dmin, hi = c.dmax;
  const std::size_t m = c.theta_descending.size();
  if (hi == lo || m == 0) return;
  const double* th = c.theta_descending.data();
  const double a = s.a;
  auto demand = [&](double theta) { return threshold_demand<Inclusive>(theta, lo, hi, a, s.inv_a, y); };
  // Users whose unit q is worth more than y form a prefix of the θ-descending order.
  auto prefix = [&](std::int32_t q, std::size_t from, std::size_t to) {
    const double shift = a * static_cast<double>(q);
    return static_cast<std::size_t>(std::partition_point(th + from, th + to,
                                                         [&](double theta) {
                                                           const double v = theta - shift;
                                                           return Inclusive ? v >= y : v > y;
                                                         }) -
                                    th);
  };
  const std::int32_t top = demand(th[0]);
  if (top == lo) return;
  const std::int32_t low = demand(th[m - 1]);
  // Users [0, p) demand `top`, users [q, m) demand `low`, the band [p, q) lies in between.
  const std::size_t p = top == low ? m : prefix(top, 0, m);
  const std::size_t q = top == low ? m : prefix(low + 1, p, m);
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
        end = prefix(level, p, end);
        out.units += static_cast<std::int64_t>(end - p);
        if (end > p) least = std::min(least, th[end - 1] - a * static_cast<double>(level));
      }
    } else {
      for (std::size_t j = p; j < q; ++j) {
        const std::int32_t d = demand(th[j]);
        out.units += d - (low + 1);
        least = std::min(least, th[j] - a * static_cast<double>(d));
      }
    }
  }
  out.min_above = std::min(out.min_above, least);
}

template <bool Inclusive>
PotentialMaximiser::Count PotentialMaximiser::count(Slope s, double y) const {
  Count out;
  for (const DemandClass& c : classes_) count_class<Inclusive>(c, s, y, out);
  return out;
}

void PotentialMaximiser::list_class(const DemandClass& c, Slope s, double lo_y, double hi_y, std::vector<double>& out) {
  const std::int32_t lo = c.dmin, hi = c.dmax;
  const std::size_t m = c.theta_descending.size();
  if (hi == lo || m == 0) return;
  const double* th = c.theta_descending.data();
  const double a = s.a;
  auto demand_at = [&](double theta, double y) { return threshold_demand<false>(theta, lo, hi, a, s.inv_a, y); };
  auto prefix = [&](std::int32_t q, double y) {
    const double shift = a * static_cast<double>(q);
    return static_cast<std::size_t>(std::partition_point(th, th + m, [&](double theta) { return theta - shift > y; }) -
                                    th);
  };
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
  if (!(hi > lo)) return result;  // not even the best unit is worth taking: M = 0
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
    std::vector<double> values;
    for (const DemandClass& k : classes_) list_class(k, s, lo, hi, values);
    SMG_CHECK(static_cast<std::int64_t>(values.size()) == n_lo - n_hi, "{} units listed in a bracket of {}",
              values.size(), n_lo - n_hi);
    std::sort(values.begin(), values.end(), std::greater<>());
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

  // Units worth exactly τ: the lowest-index users take the m − N(τ) that are left.
  const std::int64_t above = count<false>(s, result.tau).units;
  const std::int64_t tied = count<true>(s, result.tau).units - above;
  std::int64_t left = m - above;
  SMG_CHECK(left >= 1 && left <= tied, "m = {}, {} units above τ, {} at τ", m, above, tied);
  if (left == tied) return result;  // the common case: every unit worth τ is taken
  const std::size_t n = users_.size();
  for (std::size_t i = 0; i < n; ++i) {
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
