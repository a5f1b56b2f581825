#include "smg/model/population.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <utility>

#include "smg/util/error.hpp"
#include "smg/util/random.hpp"

namespace smg {

namespace {

// Standard normal density and distribution function.
double normal_pdf(double z) { return std::exp(-0.5 * z * z) / std::sqrt(2 * M_PI); }
double normal_cdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

// z with Φ(z) = p, by bisection (to the last bit), via the upper tail above p = 1/2 so
// that the tails keep their precision.
double normal_quantile(double p) {
  if (p <= 0) return -std::numeric_limits<double>::infinity();
  if (p >= 1) return std::numeric_limits<double>::infinity();
  const bool upper = p > 0.5;
  const double target = upper ? 1 - p : p;  // Φ(−|z|)
  double lo = -40, hi = 0;
  for (int k = 0; k < 200 && lo < hi; ++k) {
    const double mid = 0.5 * (lo + hi);
    if (mid == lo || mid == hi) break;
    (normal_cdf(mid) < target ? lo : hi) = mid;
  }
  const double z = 0.5 * (lo + hi);
  return upper ? -z : z;
}

}  // namespace

std::vector<std::pair<double, std::int64_t>> ThetaDistribution::discretise(std::int64_t count) const {
  std::vector<std::pair<double, std::int64_t>> out;
  const std::int64_t K = classes;
  const double k_real = static_cast<double>(K);
  if (kind == Kind::Uniform) {
    for (std::int64_t k = 0; k < K; ++k)
      out.emplace_back(first + (second - first) * (static_cast<double>(k) + 0.5) / k_real, 0);
  } else {
    // Truncated to θ > 0: bins of equal probability in [Φ(z0), 1], z0 = −mean/sd; the mean of
    // bin [z_k, z_{k+1}] is mean + sd·(φ(z_k) − φ(z_{k+1}))/(Φ(z_{k+1}) − Φ(z_k)).
    const double z0 = -first / second, p0 = normal_cdf(z0), mass = (1 - p0) / k_real;
    double z_low = z0;
    for (std::int64_t k = 0; k < K; ++k) {
      const double z_high = k + 1 == K ? std::numeric_limits<double>::infinity()
                                       : normal_quantile(p0 + (1 - p0) * static_cast<double>(k + 1) / k_real);
      const double density = normal_pdf(z_low) - (std::isinf(z_high) ? 0.0 : normal_pdf(z_high));
      double z = density / mass;
      // Rounding can only move the mean out of its bin when the bin is very narrow.
      z = std::max(z, z_low);
      if (!std::isinf(z_high)) z = std::min(z, z_high);
      out.emplace_back(std::max(first + second * z, std::numeric_limits<double>::min()), 0);
      z_low = z_high;
    }
  }
  for (std::int64_t k = 0; k < K; ++k) out[static_cast<std::size_t>(k)].second = count / K + (k < count % K ? 1 : 0);
  return out;
}

void UserGroup::validate() const {
  if (count < 1) throw Error(key + ".count", fmt::format("value {} is not allowed, must be ≥ 1", count));
  if (!counts.empty()) {
    if (!utility.empty() || theta_distribution || theta.empty())
      throw Error(key + ".counts", "needs a list theta = [...] of the same length: counts[k] users have θ = theta[k]");
    if (counts.size() != theta.size())
      throw Error(key + ".counts", fmt::format("has {} values but theta has {}; give one count per θ value",
                                               counts.size(), theta.size()));
    std::int64_t sum = 0;
    for (std::size_t k = 0; k < counts.size(); ++k) {
      if (counts[k] < 1)
        throw Error(fmt::format("{}.counts[{}]", key, k),
                    fmt::format("value {} is not allowed: a class of zero users; every count must be ≥ 1", counts[k]));
      if (counts[k] > std::numeric_limits<std::int64_t>::max() - sum)
        throw Error(key + ".counts", "the total number of users overflows");
      sum += counts[k];
    }
    if (sum != count)
      throw Error(
          key + ".counts",
          fmt::format("sum to {} users but count = {}; the counts must sum to count (or leave count out)", sum, count));
  }
  if (!utility.empty()) {
    if (!theta.empty() || theta_distribution)
      throw Error(
          key + ".utility",
          "is given together with theta; give exactly one: theta (linear H(c) = θ·c) or utility (a table H(0..cmax))");
  } else if (theta_distribution) {
    if (theta_distribution->classes < 0)
      throw Error(key + ".theta.classes",
                  fmt::format("value {} is not allowed, must be ≥ 1", theta_distribution->classes));
    if (theta_distribution->classes > count)
      throw Error(key + ".theta.classes",
                  fmt::format("value {} is more than count = {}: some classes would have zero users; must be 1 ≤ "
                              "classes ≤ count",
                              theta_distribution->classes, count));
    const ThetaDistribution& d = *theta_distribution;
    if (!std::isfinite(d.first) || !std::isfinite(d.second))
      throw Error(key + ".theta", "distribution parameters must be finite numbers");
    if (d.kind == ThetaDistribution::Kind::Uniform) {
      if (d.first <= 0)
        throw Error(key + ".theta.low",
                    fmt::format("value {} is not allowed, θ must be > 0 so low must be > 0", d.first));
      if (d.second <= d.first)
        throw Error(key + ".theta.high", fmt::format("value {} is not allowed, must be > low = {}", d.second, d.first));
    } else {
      if (d.second <= 0) throw Error(key + ".theta.sd", fmt::format("value {} is not allowed, must be > 0", d.second));
      // Truncation to θ > 0 by rejection: refuse a distribution that is mostly ≤ 0.
      if (d.first / d.second < -3)
        throw Error(key + ".theta.mean", fmt::format("mean {} with sd {} puts almost all mass at θ ≤ 0; the truncated "
                                                     "normal needs mean > −3·sd",
                                                     d.first, d.second));
    }
  } else {
    if (theta.empty())
      throw Error(key + ".theta", "is missing, every user needs θ > 0 (a number, a list or a distribution)");
    if (counts.empty() && theta.size() != 1 && static_cast<std::int64_t>(theta.size()) != count)
      throw Error(key + ".theta", fmt::format("has {} values but count = {}; give one value or exactly count values",
                                              theta.size(), count));
    for (std::size_t i = 0; i < theta.size(); ++i)
      if (!std::isfinite(theta[i]) || theta[i] <= 0)
        throw Error(theta.size() == 1 ? key + ".theta" : fmt::format("{}.theta[{}]", key, i),
                    fmt::format("value {} is not allowed, θ must be a finite number > 0", theta[i]));
  }
  if (dmin < 0) throw Error(key + ".dmin", fmt::format("value {} is not allowed, demand must be ≥ 0", dmin));
  // Groups built in code (Python) meet the file reader's limit too: sums of these stay in 32 bits.
  for (const auto& [name, v] : {std::pair{"dmin", std::optional<std::int32_t>(dmin)},
                                std::pair{"dmax", std::optional(dmax)}, std::pair{"bmax", std::optional(bmax)},
                                std::pair{"cmax", cmax}, std::pair{"initial_storage", std::optional(initial_storage)}})
    if (v && *v > kMaxUnits)
      throw Error(key + "." + name,
                  fmt::format("value {} is more than the limit of {} units; give the energies in a larger unit", *v,
                              kMaxUnits));
  if (dmin > dmax)
    throw Error(key + ".dmin", fmt::format("dmin = {} is greater than dmax = {}; must be dmin ≤ dmax", dmin, dmax));
  if (bmax < 0) throw Error(key + ".bmax", fmt::format("value {} is not allowed, must be ≥ 0", bmax));
  if (cmax && *cmax < 0) throw Error(key + ".cmax", fmt::format("value {} is not allowed, must be ≥ 0", *cmax));
  // Some action must be feasible at every storage level: c ≥ b + d − bmax is hardest at
  // b = bmax, where it needs some d ∈ D with d ≤ cmax, i.e. dmin ≤ cmax.
  if (cmax && *cmax < dmin)
    throw Error(key + ".cmax",
                fmt::format("cmax = {} < dmin = {}: at storage level b = bmax = {} no action is feasible "
                            "(b + d − bmax ≤ c ≤ cmax needs d ≤ cmax); must be cmax ≥ dmin",
                            *cmax, dmin, bmax));
  if (initial_storage < 0 || initial_storage > bmax)
    throw Error(key + ".initial_storage",
                fmt::format("value {} is outside the storage levels 0..bmax = 0..{}", initial_storage, bmax));
  physics.validate(key, bmax);
  // Magnitudes: H(c) = θ·c must stay within kMaxPayoff for every c ≤ cmax.
  const double c_top = static_cast<double>(cmax.value_or(dmax + bmax));
  const double theta_top = theta_distribution ? (theta_distribution->kind == ThetaDistribution::Kind::Uniform
                                                     ? theta_distribution->second
                                                     : theta_distribution->first + 40 * theta_distribution->second)
                           : theta.empty()    ? 0.0
                                              : *std::max_element(theta.begin(), theta.end());
  if (theta_top * c_top > kMaxPayoff)
    throw Error(key + ".theta",
                fmt::format("θ = {:g} with cmax = {:g} makes utilities H(c) = θ·c up to {:g}, beyond the ±{:g} smg "
                            "computes payoffs in; scale the units of θ (and of prices and costs) down",
                            theta_top, c_top, theta_top * c_top, kMaxPayoff));
  if (!utility.empty()) {
    const std::int32_t c_max = cmax.value_or(dmax + bmax);
    if (static_cast<std::int64_t>(utility.size()) != std::int64_t{c_max} + 1)
      throw Error(key + ".utility", fmt::format("has {} values, must have cmax + 1 = {} (H(0), H(1), ..., H({}))",
                                                utility.size(), std::int64_t{c_max} + 1, c_max));
    for (std::size_t c = 0; c < utility.size(); ++c)
      if (!std::isfinite(utility[c]) || std::abs(utility[c]) > kMaxPayoff)
        throw Error(
            fmt::format("{}.utility[{}]", key, c),
            fmt::format("value {} is not allowed, must be a finite number within ±{:g}", utility[c], kMaxPayoff));
  }
}

std::int64_t count_users(const std::vector<UserGroup>& groups) {
  std::int64_t n = 0;
  for (const UserGroup& g : groups) {
    if (g.count < 1) throw Error(g.key + ".count", fmt::format("value {} is not allowed, must be ≥ 1", g.count));
    if (g.count > std::numeric_limits<std::int64_t>::max() - n)
      throw Error(g.key + ".count", "total number of users overflows");
    n += g.count;
  }
  return n;
}

Population Population::without_storage() const {
  Population p = *this;
  std::fill(p.bmax.begin(), p.bmax.end(), 0);
  std::fill(p.initial_storage.begin(), p.initial_storage.end(), 0);
  if (physics.empty()) return p;
  // Only own generation is left of each physics; entries that become equal are merged, and
  // none is kept when nobody has own generation (the representation of from_groups).
  p.physics.clear();
  std::vector<std::int32_t> index(physics.size());
  for (std::size_t k = 0; k < physics.size(); ++k) {
    StoragePhysics g;
    g.generation_share = physics[k].generation_share;
    g.generation = physics[k].generation;
    auto same = std::find(p.physics.begin(), p.physics.end(), g);
    if (same == p.physics.end()) same = p.physics.insert(same, g);
    index[k] = static_cast<std::int32_t>(same - p.physics.begin());
  }
  if (std::all_of(p.physics.begin(), p.physics.end(), [](const StoragePhysics& g) { return g.is_default(); })) {
    p.physics.clear();
    p.physics_index.clear();
    return p;
  }
  for (std::int32_t& i : p.physics_index) i = index[static_cast<std::size_t>(i)];
  return p;
}

Population Population::from_groups(const std::vector<UserGroup>& groups) {
  if (groups.empty()) throw Error("users", "no users given; a scenario needs at least one [[users]] group (n ≥ 1)");
  for (const UserGroup& g : groups) g.validate();
  const auto n = static_cast<std::size_t>(count_users(groups));
  Population p;
  p.theta.reserve(n);
  for (auto* v : {&p.dmin, &p.dmax, &p.bmax, &p.cmax, &p.initial_storage}) v->reserve(n);
  bool tables = false;
  for (const UserGroup& g : groups) tables = tables || !g.utility.empty();
  if (tables) p.utility_index.reserve(n);
  bool physics = false;
  for (const UserGroup& g : groups) physics = physics || !g.physics.is_default();
  if (physics) p.physics_index.reserve(n);
  for (const UserGroup& g : groups) {
    p.group_first.push_back(p.theta.size());
    p.group_keys.push_back(g.key);
    p.group_lines.push_back(g.line);
    if (tables) {
      p.utility_index.insert(p.utility_index.end(), static_cast<std::size_t>(g.count),
                             g.utility.empty() ? -1 : static_cast<std::int32_t>(p.utility_tables.size()));
      if (!g.utility.empty()) p.utility_tables.push_back(g.utility);
    }
    if (physics) {
      auto same = std::find(p.physics.begin(), p.physics.end(), g.physics);
      if (same == p.physics.end()) same = p.physics.insert(same, g.physics);
      p.physics_index.insert(p.physics_index.end(), static_cast<std::size_t>(g.count),
                             static_cast<std::int32_t>(same - p.physics.begin()));
    }
    // A histogram of θ (given, or a discretised distribution): counts[k] users at θ_k.
    std::vector<std::pair<double, std::int64_t>> histogram;
    if (!g.counts.empty())
      for (std::size_t k = 0; k < g.counts.size(); ++k) histogram.emplace_back(g.theta[k], g.counts[k]);
    else if (g.theta_distribution && g.theta_distribution->classes > 0)
      histogram = g.theta_distribution->discretise(g.count);
    std::size_t bin = 0;
    std::int64_t left = histogram.empty() ? 0 : histogram[0].second;
    std::optional<Rng> rng;
    if (g.theta_distribution && histogram.empty()) rng.emplace(g.theta_distribution->seed);
    for (std::int64_t k = 0; k < g.count; ++k) {
      double theta;
      if (!g.utility.empty()) {
        theta = 0;
      } else if (!histogram.empty()) {
        while (left == 0) left = histogram[++bin].second;
        theta = histogram[bin].first;
        --left;
      } else if (!g.theta_distribution) {
        theta = g.theta.size() == 1 ? g.theta[0] : g.theta[static_cast<std::size_t>(k)];
      } else if (g.theta_distribution->kind == ThetaDistribution::Kind::Uniform) {
        const ThetaDistribution& d = *g.theta_distribution;
        do theta = d.first + (d.second - d.first) * rng->uniform01();
        while (theta <= 0);
      } else {
        const ThetaDistribution& d = *g.theta_distribution;
        do theta = d.first + d.second * rng->normal();
        while (theta <= 0);
      }
      p.theta.push_back(theta);
      p.dmin.push_back(g.dmin);
      p.dmax.push_back(g.dmax);
      p.bmax.push_back(g.bmax);
      p.cmax.push_back(g.cmax.value_or(g.dmax + g.bmax));
      p.initial_storage.push_back(g.initial_storage);
    }
  }
  return p;
}

void Population::require_linear_utility(const std::string& what) const {
  for (std::size_t i = 0; i < size(); ++i)
    if (!linear_utility(i))
      throw Error("users", fmt::format("user {} has a utility table (nonlinear H); {} needs linear utility H(c) = θ·c "
                                       "(docs/model.md 3); solve the storage game directly with smg learn",
                                       i + 1, what));
}

std::size_t Population::group_of(std::size_t i) const {
  if (group_first.empty()) return 0;
  const auto after = std::upper_bound(group_first.begin(), group_first.end(), i);
  return after == group_first.begin() ? 0 : static_cast<std::size_t>(after - group_first.begin() - 1);
}

std::string Population::user_key(std::size_t i, const std::string& field) const {
  if (group_keys.empty()) return "users";
  return group_keys[group_of(i)] + "." + field;
}

}  // namespace smg
