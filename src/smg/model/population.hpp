#pragma once
// The followers (docs/model.md 2.4): users described in groups (a count and parameters; θ as a
// list, one value, a histogram of values with counts, a seeded distribution, or a
// distribution discretised into K classes) and expanded into flat per-user arrays (struct
// of arrays) that the solvers read. The storage game groups identical users into classes.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "smg/model/storage_physics.hpp"

namespace smg {

/// The largest magnitude of a payoff term smg accepts (a utility H_i(c), a payment P·d, a
/// leader stage payoff): far beyond any real scenario, and far enough below the largest
/// double (1.8e308) that every sum over users, stages and iterations stays finite.
inline constexpr double kMaxPayoff = 1e200;

/// θ from a named distribution: drawn per user with its own seed, or (classes > 0)
/// discretised into `classes` equal-probability bins, each at its conditional mean with an
/// equal share of the group's users (the first count % classes bins one more).
struct ThetaDistribution {
  enum class Kind { Uniform, Normal };
  Kind kind = Kind::Uniform;
  double first = 0;   ///< uniform: low;  normal: mean
  double second = 0;  ///< uniform: high; normal: standard deviation (truncated to θ > 0)
  std::uint64_t seed = 0;
  std::int64_t classes = 0;  ///< > 0: discretised into this many classes (no seed); 0: drawn

  /// The discretised classes for `count` users: (θ, users) per bin, by increasing θ.
  /// Needs classes ≥ 1 (validated).
  std::vector<std::pair<double, std::int64_t>> discretise(std::int64_t count) const;
};

/// One [[users]] entry of a scenario.
struct UserGroup {
  std::int64_t count = 1;
  std::vector<double> theta;  ///< `count` values, or one shared value
  /// With `theta`: a histogram, counts[k] users at θ = theta[k] (Σ counts = count).
  std::vector<std::int64_t> counts;
  std::optional<ThetaDistribution> theta_distribution;  ///< instead of `theta`
  /// General utility H(0..cmax) (docs/model.md 5.4), instead of θ: exactly one of the two is given.
  std::vector<double> utility;
  std::int32_t dmin = 0;
  std::int32_t dmax = 0;
  std::int32_t bmax = 0;
  std::optional<std::int32_t> cmax;  ///< default dmax + bmax
  std::int32_t initial_storage = 0;
  /// Battery physics and own generation (issue 10); the defaults are ideal storage.
  StoragePhysics physics;
  std::string key = "users[0]";  ///< where the group is, for messages
  std::size_t line = 0;          ///< the line of its [[users]] table in the scenario file; 0 if none

  /// Throws smg::Error (keys "users[2].theta", …) on any rule of docs/model.md 2.4 broken.
  void validate() const;
};

/// Every user, flat. Index i = 0..n−1 in the order of the groups.
struct Population {
  std::vector<double> theta;  ///< θ_i; 0 for a user with a utility table
  std::vector<std::int32_t> dmin, dmax, bmax, cmax, initial_storage;
  /// General utilities (docs/model.md 5.4): empty when every user is linear; else per user an index
  /// into `utility_tables` (H(0..cmax)), or −1 for linear H(c) = θ·c.
  std::vector<std::int32_t> utility_index;
  std::vector<std::vector<double>> utility_tables;
  /// Battery physics and own generation: empty when every user has the defaults (ideal
  /// storage, no own generation); else per user an index into `physics`.
  std::vector<std::int32_t> physics_index;
  std::vector<StoragePhysics> physics;
  /// The [[users]] groups the users came from (from_groups): group k holds users
  /// group_first[k] .. group_first[k + 1] − 1 (the last up to n − 1), named group_keys[k]
  /// ("users[0]", …). Empty for users built otherwise: then one group of everybody.
  std::vector<std::size_t> group_first;
  std::vector<std::string> group_keys;
  std::vector<std::size_t> group_lines;  ///< each group's line in the scenario file (0 if none)

  /// The group of user i (an index into group_keys); 0 when there are no groups.
  std::size_t group_of(std::size_t i) const;
  /// The key of the group of user i with `field` ("users[1].cmax"), or "users" without groups.
  std::string user_key(std::size_t i, const std::string& field) const;

  std::size_t size() const { return theta.size(); }
  bool linear_utility(std::size_t i) const { return utility_index.empty() || utility_index[i] < 0; }
  /// H_i(c) for c ∈ 0..cmax_i.
  double utility(std::size_t i, std::int32_t c) const {
    return linear_utility(i) ? theta[i] * c
                             : utility_tables[static_cast<std::size_t>(utility_index[i])][static_cast<std::size_t>(c)];
  }
  /// The physics of user i (the defaults when `physics_index` is empty).
  const StoragePhysics& storage_physics(std::size_t i) const {
    static const StoragePhysics ideal;
    return physics_index.empty() ? ideal : physics[static_cast<std::size_t>(physics_index[i])];
  }
  /// Throws smg::Error naming the first user with a utility table: `what` needs linear utility.
  void require_linear_utility(const std::string& what) const;

  /// Bytes that one user takes in a Population.
  static constexpr std::size_t bytes_per_user = sizeof(double) + 5 * sizeof(std::int32_t);

  /// Validates and expands the groups (θ distributions drawn with their seeds).
  static Population from_groups(const std::vector<UserGroup>& groups);

  /// The same users without batteries: bmax = b¹ = 0 and the battery keys of their physics at
  /// the ideal defaults; θ, utilities, D, cmax and own generation as they are.
  Population without_storage() const;
};

/// Total users in the groups, without allocating them; throws if it overflows.
std::int64_t count_users(const std::vector<UserGroup>& groups);

}  // namespace smg
