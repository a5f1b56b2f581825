#pragma once
// Exact evaluation on the tree of renewable-path prefixes (docs/model.md 4.6). Each node is a path
// (e¹..e^t) with positive probability; given the path the users' storage processes are
// independent, so carrying per class a distribution over b (that of each member) is exact.
// Optionally, in the same depth-first pass, every class's best response over history-dependent strategies (actions
// may depend on the whole renewable path and the own storage level): by backward induction
// on the tree against E[D_−i | path], which is exact because the price is affine in D_−i.

#include <optional>
#include <vector>

#include "smg/storage_game/evaluation.hpp"

namespace smg {

struct PathTreeResult {
  ProfileEvaluation evaluation;
  /// V_i(BR_i, π_−i) of a member of class i with the history-dependent best response; with
  /// best responses only.
  std::vector<double> best_response_values;
};

/// Throws smg::Error if the tree has more than `node_limit` positive-probability nodes.
PathTreeResult evaluate_path_tree(const StorageGame& game, const Policy& policy, bool best_responses,
                                  std::uint64_t node_limit = 1'000'000);

/// The CCE gap's pieces (cce_gap.hpp). The nodes are numbered in the walk's depth-first order,
/// which depends on the chain only; per node `classes()` entries, E[D_−i | path] of a member
/// of each class. The evaluation of `policy`, adding every node's entries times `weight` to
/// `others` (sized nodes × classes on first use, zeros).
PathTreeResult evaluate_path_tree_adding_others(const StorageGame& game, const Policy& policy, double weight,
                                                std::vector<double>& others, std::uint64_t node_limit = 1'000'000);
/// Every class's best value over history-dependent strategies (as evaluate_path_tree's best
/// responses) against the given E[D_−i | path] per node, laid out as above.
std::vector<double> path_tree_best_responses(const StorageGame& game, const std::vector<double>& others,
                                             std::uint64_t node_limit = 1'000'000);

}  // namespace smg
