#pragma once
// Exact potential maximiser of a G2 stage game (docs/model.md 3.7), the default equilibrium
// selection. Raising user i from d_i − 1 to d_i changes φ by v − b − a·D, where
// v = θ_i − a·d_i is that unit's value and D the total before it. Greedy from d = dmin,
// always taking the unit of largest value (ties: lower user index) while the change is
// > 0, reaches a global maximiser of φ, hence a pure Nash equilibrium.
//
// With units ranked by value v_0 ≥ v_1 ≥ …, unit m is taken iff v_m > L(m) := b + a·(D0 + m)
// (D0 = Σ dmin), a prefix of length M. The greedy is therefore a threshold on unit values:
// every unit worth more than τ = v_{M−1} is taken, and of those worth exactly τ the
// lowest-index users get what is left. A user's demand is then dmin + (its units worth
// more than τ), which follows in O(1) from ⌊(θ_i − τ)/a⌋, whatever the range D_i.
//
// M and τ come from a bisection on the unit value y, with N(y) = #units worth more than y
// counted from the users sorted by θ once (in classes of equal (dmin, dmax)): users that
// take all or none of their units at y are ranges of the sorted order found by binary
// search, and only the band in between is counted, user by user or level by level,
// whichever is shorter. Once a bracket holds few units they are listed and ranked.
//
// With wide ranges D_i that band can hold many users at every bisection step. Then M is
// searched on the unit count m instead: M = min{m : N(L(m)) ≤ m}, where g(m) = N(L(m)) − m
// falls by at least 1 per unit of m. For the band a prefix sum of θ gives Σ (θ_j − y)/a,
// within about one unit per user of the exact count, which decides most steps, and g
// falls by about the band's size per unit of m: only the last one or two steps count the
// band exactly. τ (for profiles) is then the M-th largest unit value, searched on y
// between L(M − 1) and L(M).
//
// Across processes (docs/parallel.md) each process sorts and counts only the users of its
// part (a contiguous range of user indices); every count N(y) is the sum of the parts'
// (ProcessGroup::sum, exact integers), the least value above y their minimum, and the few
// units of a listed bracket are gathered from every part before they are ranked. Every
// decision of the search reads only these, so every process takes the serial run's steps
// and finds its τ, M and tie split exactly. The bounds of the wide search are each part's
// own (looser or tighter than the serial run's) but the M they lead to is the same: it is
// the one m with g(m) ≤ 0 < g(m − 1).

#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "smg/model/population.hpp"
#include "smg/model/pricing_rule.hpp"
#include "smg/util/large_buffer.hpp"
#include "smg/util/process_group.hpp"

namespace smg {

/// The demand of a user with θ and D = {dmin..dmax} at a unit-value threshold τ for price
/// slope a (inv_a = 1/a): dmin plus the number of its units q ∈ (dmin, dmax] worth θ − a·q
/// more than τ (at least τ if `Inclusive`). The predicate is monotone in q, so the estimate
/// ⌊(θ − τ)/a⌋ clipped to D, exact but for rounding, is corrected by stepping (rarely).
template <bool Inclusive>
inline std::int32_t threshold_demand(double theta, std::int32_t dmin, std::int32_t dmax, double a, double inv_a,
                                     double tau) {
  auto worth = [&](std::int32_t q) {
    const double v = theta - a * static_cast<double>(q);
    return Inclusive ? v >= tau : v > tau;
  };
  double r = (theta - tau) * inv_a;
  if (!(r > dmin)) r = dmin;  // also NaN
  if (r > dmax) r = dmax;
  auto d = static_cast<std::int32_t>(r);
  while (d > dmin && !worth(d)) --d;
  while (d < dmax && worth(d + 1)) ++d;
  return d;
}

class PotentialMaximiser {
 public:
  /// Sorts the users by θ once; `users` must outlive the maximiser.
  explicit PotentialMaximiser(const Population& users);
  /// Across the processes of `group` (collective): this process sorts and counts the users
  /// [part.first, part.first + part.count) of `users`, the others theirs (the parts of all
  /// processes, in rank order, cover 0..n−1). Every call below is then collective too, and
  /// gives every process the same answer, the one of the maximiser over all users.
  PotentialMaximiser(const Population& users, const ProcessGroup& group, ProcessPart part);

  /// The greedy maximiser of one stage game as a threshold on unit values: user i takes
  /// its units worth more than τ, and also those worth exactly τ if i < cut; user `cut`
  /// (if < n) takes `cut_units` of those.
  struct Threshold {
    double a = 0, inv_a = 0;                               ///< the stage game's price slope and 1/a
    double tau = std::numeric_limits<double>::infinity();  ///< v_{M−1}; +∞ when no unit is taken
    std::size_t cut = 0;
    std::int32_t cut_units = 0;
    std::int64_t total = 0;  ///< D* = D0 + M

    /// d_i* of user i with θ_i and D_i = {dmin..dmax}.
    std::int32_t demand(std::size_t i, double theta, std::int32_t dmin, std::int32_t dmax) const {
      if (i < cut) return threshold_demand<true>(theta, dmin, dmax, a, inv_a, tau);
      const std::int32_t d = threshold_demand<false>(theta, dmin, dmax, a, inv_a, tau);
      return i == cut ? d + cut_units : d;
    }
  };

  /// The threshold of the maximiser for price P = a·D + b. Without `for_profile` only
  /// `total` is meant to be read (the split of tied units is skipped).
  Threshold threshold(StageCoefficients c, bool for_profile = true) const;
  /// Total demand D* = D0 + M at the greedy maximiser of φ.
  std::int64_t total(StageCoefficients c) const { return threshold(c, false).total; }
  /// Writes the maximiser d* (one entry per user) to `demands`; returns its total.
  std::int64_t profile(StageCoefficients c, std::span<std::int32_t> demands) const;

  /// Units with value θ − a·q > x over all users and levels (N(x) above).
  std::int64_t units_above(double a, double x) const;
  /// Estimated basic steps of one threshold(c, for_profile): the search's steps times the
  /// cost of a count (two binary searches per class and its band, by level or by user) or
  /// of a bound, and with `for_profile` the search for τ and the split of ties. Across
  /// processes: the largest of the processes' estimates for their parts.
  double operations(bool for_profile) const;
  /// Whether every user of this process's part has the same D_i (then the solver's loops
  /// have constant bounds).
  bool single_class() const { return classes_.size() <= 1; }
  /// This process's users: first, count.
  ProcessPart part() const { return {first_, last_ - first_}; }

 private:
  struct DemandClass {
    std::int32_t dmin = 0, dmax = 0;
    LargeBuffer<double> theta_descending;
    /// Wide classes only (dmax − dmin > kWideClass): theta_prefix[k] = Σ_{j<k} θ_j in the
    /// order above, and Σ |θ_j|, max |θ_j| for the rounding bounds.
    std::vector<long double> theta_prefix;
    double theta_abs_sum = 0, theta_abs_max = 0;
  };
  struct Count {
    std::int64_t units = 0;                                      ///< N(y)
    double min_above = std::numeric_limits<double>::infinity();  ///< least value > y (strict count only)
  };
  struct Bounds {
    std::int64_t lower = 0, upper = 0;  ///< lower ≤ N(y) ≤ upper
  };
  struct Slope {
    double a, inv_a;
  };
  /// Users [0, p) of a class demand `top` at y, users [q, m) demand `low`, the band [p, q)
  /// lies strictly in between.
  struct Split {
    std::int32_t top, low;
    std::size_t p, q;
  };
  template <bool Inclusive>
  static Split split_class(const DemandClass& c, Slope s, double y);
  /// N(y) over this process's users.
  template <bool Inclusive>
  Count local_count(Slope s, double y) const;
  /// N(y) over every process's users (collective).
  template <bool Inclusive>
  Count count(Slope s, double y) const;
  /// The least of every process's `x` (collective).
  double least(double x) const;
  /// The values in (lo, hi] of every process's units, in decreasing order (collective).
  std::vector<double> ranked_values(Slope s, double lo, double hi) const;
  template <bool Inclusive>
  static void count_class(const DemandClass& c, Slope s, double y, Count& out);
  /// N(y) within bounds, exact where that is cheap (O(log m) per class).
  Bounds bound(Slope s, double y) const;
  /// M by the search on m above (wide classes); `line(m)` is L(m).
  template <class Line>
  std::int64_t taken_units(Slope s, const Line& line) const;
  /// v_{r−1}, the r-th largest unit value, given N(lo) ≥ r > N(hi) = n_hi (exact).
  double unit_value_of_rank(Slope s, std::int64_t r, double lo, double hi, std::int64_t n_hi) const;
  /// `result` with τ set for M = m units: the split of the units worth exactly τ.
  Threshold split_ties(Slope s, std::int64_t m, Threshold result) const;
  /// `result` with the cut among this process's users: the `left` tied units left for them.
  Threshold split_ties_from(Slope s, std::int64_t left, Threshold result) const;
  /// Appends the values in (lo, hi] of the class's units.
  static void list_class(const DemandClass& c, Slope s, double lo, double hi, std::vector<double>& out);

  const Population& users_;
  const ProcessGroup* group_;
  std::int64_t first_ = 0, last_ = 0;  // this process's users [first_, last_)
  std::vector<DemandClass> classes_;
  bool wide_ = false;            // some class (of any process) is wide
  std::int64_t base_total_ = 0;  // D0 = Σ dmin, over every process's users
  std::int64_t unit_count_ = 0;  // U = Σ (dmax − dmin), over every process's users
};

}  // namespace smg
