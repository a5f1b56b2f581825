#include "smg/demand_game/potential_maximiser.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <map>

#include "smg/model/error.hpp"
#include "smg/util/parallel.hpp"

namespace smg {
namespace {

// Order-preserving map of doubles (no NaN) to unsigned integers, for exact bisection.
std::uint64_t ordered_key(double x) {
  const auto bits = std::bit_cast<std::uint64_t>(x);
  return (bits >> 63) ? ~bits : bits | (std::uint64_t{1} << 63);
}
double from_ordered_key(std::uint64_t key) {
  return std::bit_cast<double>((key >> 63) ? key & ~(std::uint64_t{1} << 63) : ~key);
}

}  // namespace

PotentialMaximiser::PotentialMaximiser(const Population& users) : users_(users) {
  std::map<std::pair<std::int32_t, std::int32_t>, std::size_t> class_of;
  for (std::size_t i = 0; i < users.size(); ++i) {
    const auto key = std::pair{users.dmin[i], users.dmax[i]};
    auto [it, inserted] = class_of.try_emplace(key, classes_.size());
    if (inserted) classes_.push_back({users.dmin[i], users.dmax[i], {}});
    classes_[it->second].theta_descending.push_back(users.theta[i]);
    base_total_ += users.dmin[i];
    unit_count_ += users.dmax[i] - users.dmin[i];
  }
  for (DemandClass& c : classes_) std::sort(c.theta_descending.begin(), c.theta_descending.end(), std::greater<>());
}

std::int64_t PotentialMaximiser::units_above(double a, double x) const {
  std::int64_t count = 0;
  for (const DemandClass& c : classes_) {
    const auto& th = c.theta_descending;
    auto end = th.end();
    for (std::int32_t k = c.dmin; k < c.dmax; ++k) {
      const double shift = a * static_cast<double>(k + 1);
      // Units of level k above x form a prefix of the θ-descending order; the prefix
      // for level k+1 is no longer, so each search starts from the last one's end.
      end = std::partition_point(th.begin(), end, [&](double theta) { return theta - shift > x; });
      if (end == th.begin()) break;
      count += end - th.begin();
    }
  }
  return count;
}

std::int64_t PotentialMaximiser::taken_units(StageCoefficients c) const {
  std::int64_t lo = 0, hi = unit_count_;  // N(L(U)) ≤ U always holds
  while (lo < hi) {
    const std::int64_t mid = lo + (hi - lo) / 2;
    const double line = c.b + c.a * static_cast<double>(base_total_ + mid);
    if (units_above(c.a, line) <= mid)
      hi = mid;
    else
      lo = mid + 1;
  }
  return lo;
}

double PotentialMaximiser::marginal_unit_value(double a, std::int64_t m) const {
  // The m-th largest unit value is the smallest x with N(x) < m.
  std::uint64_t lo = ordered_key(-std::numeric_limits<double>::infinity());  // N(lo) = U ≥ m
  double top = -std::numeric_limits<double>::infinity();
  for (const DemandClass& c : classes_)
    if (c.dmax > c.dmin) top = std::max(top, c.theta_descending.front() - a * static_cast<double>(c.dmin + 1));
  std::uint64_t hi = ordered_key(top);  // N(top) = 0 < m
  while (hi - lo > 1) {
    const std::uint64_t mid = lo + (hi - lo) / 2;
    if (units_above(a, from_ordered_key(mid)) < m)
      hi = mid;
    else
      lo = mid;
  }
  return from_ordered_key(hi);
}

std::int64_t PotentialMaximiser::total(StageCoefficients c) const { return base_total_ + taken_units(c); }

std::int64_t PotentialMaximiser::profile(StageCoefficients c, std::span<std::int32_t> demands) const {
  SMG_CHECK(demands.size() == users_.size(), "profile has {} entries for {} users", demands.size(), users_.size());
  const std::int64_t m = taken_units(c);
  const double a = c.a;
  const std::size_t n = users_.size();
  if (m == 0) {
    std::copy(users_.dmin.begin(), users_.dmin.end(), demands.begin());
    return base_total_;
  }
  // Every unit with value above τ is taken; of the units worth exactly τ the lowest-index
  // users get the remaining ones.
  const double tau = marginal_unit_value(a, m);
  const std::int32_t* dmin = users_.dmin.data();
  const std::int32_t* dmax = users_.dmax.data();
  const double* theta = users_.theta.data();
  // Branch-free count of each user's units above τ; one demand class (the common case)
  // gets constant loop bounds, which the compiler turns into straight-line code.
  if (classes_.size() == 1) {
    const std::int32_t lo = classes_[0].dmin, hi = classes_[0].dmax;
#pragma omp parallel for schedule(static) if (n >= kParallelThreshold)
    for (std::size_t i = 0; i < n; ++i) {
      std::int32_t d = lo;
      for (std::int32_t k = lo; k < hi; ++k) d += theta[i] - a * static_cast<double>(k + 1) > tau;
      demands[i] = d;
    }
  } else {
#pragma omp parallel for schedule(static) if (n >= kParallelThreshold)
    for (std::size_t i = 0; i < n; ++i) {
      std::int32_t d = dmin[i];
      for (std::int32_t k = dmin[i]; k < dmax[i]; ++k) d += theta[i] - a * static_cast<double>(k + 1) > tau;
      demands[i] = d;
    }
  }
  std::int64_t remaining = m - units_above(a, tau);
  SMG_CHECK(remaining >= 1, "m = {}, {} units above τ", m, m - remaining);
  for (std::size_t i = 0; i < n && remaining > 0; ++i)
    while (remaining > 0 && demands[i] < dmax[i] && theta[i] - a * static_cast<double>(demands[i] + 1) == tau) {
      ++demands[i];
      --remaining;
    }
  SMG_CHECK(remaining == 0, "{} tied units not placed", remaining);
  return base_total_ + m;
}

}  // namespace smg
