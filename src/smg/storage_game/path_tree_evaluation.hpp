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

}  // namespace smg
