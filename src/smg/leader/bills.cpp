#include "smg/leader/bills.hpp"

#include "smg/util/error.hpp"

namespace smg {
namespace {

/// The groups of `users` with their first and one-past-last users, and a zero total.
struct GroupRange {
  std::size_t first = 0, last = 0;
};

std::vector<GroupRange> ranges(const Population& users, std::vector<GroupBill>& bills) {
  std::vector<GroupRange> r;
  const std::size_t n = users.size();
  if (users.group_first.empty()) {
    r.push_back({0, n});
    bills.push_back({"users", static_cast<std::int64_t>(n), 0});
    return r;
  }
  SMG_CHECK(users.group_first.size() == users.group_keys.size(), "{} groups, {} keys", users.group_first.size(),
            users.group_keys.size());
  for (std::size_t k = 0; k < users.group_first.size(); ++k) {
    const std::size_t last = k + 1 < users.group_first.size() ? users.group_first[k + 1] : n;
    r.push_back({users.group_first[k], last});
    bills.push_back({users.group_keys[k], static_cast<std::int64_t>(last - users.group_first[k]), 0});
  }
  return r;
}

}  // namespace

std::vector<GroupBill> group_bills(const Population& users, const DemandGameSolution& solution) {
  std::vector<GroupBill> bills;
  if (!solution.has_profiles()) return bills;
  SMG_CHECK(solution.users == users.size(), "a solution of {} users, a population of {}", solution.users,
            users.size());
  const std::vector<GroupRange> groups = ranges(users, bills);
  for (std::size_t s = 0; s < solution.outcomes.size(); ++s) {
    const StageOutcome& o = solution.outcomes[s];
    if (o.probability == 0) continue;
    for (std::size_t k = 0; k < groups.size(); ++k) {
      std::int64_t demand = 0;  // Σ_{i ∈ group} d_i*(t, e), exact
      for (std::size_t i = groups[k].first; i < groups[k].last; ++i) demand += solution.demand(static_cast<int>(s), i);
      bills[k].total += o.probability * o.price * static_cast<double>(demand);
    }
  }
  return bills;
}

std::vector<GroupBill> group_bills(const Population& users, const std::vector<std::uint32_t>& class_of,
                                   const std::vector<double>& class_bills) {
  std::vector<GroupBill> bills;
  if (class_bills.empty()) return bills;
  SMG_CHECK(class_of.size() == users.size(), "{} users' classes, a population of {}", class_of.size(), users.size());
  const std::vector<GroupRange> groups = ranges(users, bills);
  for (std::size_t k = 0; k < groups.size(); ++k)
    for (std::size_t i = groups[k].first; i < groups[k].last; ++i) {
      SMG_CHECK(class_of[i] < class_bills.size(), "user {} of class {}, {} classes", i, class_of[i], class_bills.size());
      bills[k].total += class_bills[class_of[i]];
    }
  return bills;
}

std::vector<GroupBill> group_bills(const Population& users, const FlatTariffResponse& flat, int stages) {
  std::vector<GroupBill> bills;
  SMG_CHECK(flat.demands.size() == users.size(), "a flat response of {} users, a population of {}",
            flat.demands.size(), users.size());
  const std::vector<GroupRange> groups = ranges(users, bills);
  for (std::size_t k = 0; k < groups.size(); ++k) {
    std::int64_t demand = 0;
    for (std::size_t i = groups[k].first; i < groups[k].last; ++i) demand += flat.demands[i];
    bills[k].total = stages * flat.price * static_cast<double>(demand);
  }
  return bills;
}

}  // namespace smg
