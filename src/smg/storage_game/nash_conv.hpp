#pragma once
// NashConv(π) = (1/n)·Σ_i [V_i(BR_i(π_−i), π_−i) − V_i(π)] (docs/model.md 2.5, 4.6): the mean per
// user (exploitability per user), reported with the sum over users Σ_i [...] (OpenSpiel's
// nash_conv). Computed per class: every member of a class has the same gain, so the sum is
// Σ_classes count·gain. The best response class is said in the result:
//   history tree  exact best responses over history-dependent strategies (actions may depend
//                 on the whole renewable path and the own storage) on the tree of path
//                 prefixes; it bounds every PMS deviation, so it is a certificate;
//   markov MDP    beyond the tree limit: each class's MDP (docs/model.md 4.5) with
//                 m_−i(t, e) = E[D_−i^t | e^t = e] from the lattice; gains are measured in
//                 that model. Exact, and a certificate, when every class's demand at (t, e)
//                 does not depend on its storage (then the user's problem is that MDP).

#include <cstdint>
#include <string>
#include <vector>

#include "smg/demand_game/demand_game_solution.hpp"
#include "smg/storage_game/storage_game.hpp"

namespace smg {

enum class BestResponseClass { Auto, HistoryTree, MarkovMdp };

/// "auto", "tree", "markov"; throws smg::Error naming `option` otherwise.
BestResponseClass parse_best_response_class(const std::string& name, const std::string& option = "nashconv");
/// "history tree" or "markov MDP".
std::string to_string(BestResponseClass c);

struct NashConvOptions {
  /// Auto (default): the history tree when it has at most `node_limit` nodes, else the
  /// Markov MDP.
  BestResponseClass best_response = BestResponseClass::Auto;
  std::uint64_t node_limit = 1'000'000;  ///< default 10^6
};

struct NashConvResult {
  double sum_over_users = 0;  ///< Σ over users of V_i(BR_i, π_−i) − V_i(π) (OpenSpiel's nash_conv)
  double mean_per_user = 0;   ///< sum_over_users / n: NashConv of docs/model.md 2.5, exploitability per user
  BestResponseClass method = BestResponseClass::HistoryTree;  ///< the class used
  bool certificate = true;                                    ///< the value bounds every PMS deviation (exact)
  /// V_i(π) of a member of class i (Markov MDP: in the lattice model); per user for
  /// lifted_policy_nashconv with per_user, where members of a class may differ.
  std::vector<double> values;
  std::vector<double> best_response_values;  ///< V_i(BR_i, π_−i), indexed as `values`
  double seconds = 0;

  /// "history tree" / "markov MDP" plus "(exact)" or "(approximate)".
  std::string method_name() const;
};

/// NashConv of `policy` on `game`. On a window of the game (StorageGame::window: each process its
/// classes, the windows tiling the game in rank order; Markov MDP only) a collective: `values` and
/// `best_response_values` are the window's classes', the sums over users the whole game's, with
/// its bits (each sum over classes continues the processes before in class order).
NashConvResult nash_conv(const StorageGame& game, const Policy& policy, const NashConvOptions& options = {});

/// NashConv of the lifted G2 equilibrium (docs/model.md 3.5) given its per-user demands d*(t, e)
/// (stage-major, DemandGameSolution::demands). The lifted demands depend on (t, e) only, so
/// the Markov MDP against the exact E[D_−i | e] is exact: a certificate, computed without
/// storing a mixed policy. G2 may give members of one class different demands, so the
/// MDPs are solved once per distinct (class, demands over every (t, e)) pair: O(n·T·L) to
/// group the users plus O(T·L·B·A) per pair. `values` and `best_response_values` are per
/// user (n entries) with `per_user`, else empty.
NashConvResult lifted_policy_nashconv(const StorageGame& game, const Population& users,
                                      const DemandGameSolution& solution, bool per_user = false);

/// NashConv as every output reports it. Each gain is ≥ 0 in exact arithmetic, so a mean
/// per user in (−1e-12, 0) is rounding: it is reported as 0, and so is the sum then (also
/// a sum in (−1e-12, 0)). Anything else is reported as it is.
struct ReportedNashConv {
  double sum_over_users = 0;
  double mean_per_user = 0;
};
ReportedNashConv reported_nashconv(double sum_over_users, double mean_per_user);
inline ReportedNashConv reported_nashconv(const NashConvResult& r) {
  return reported_nashconv(r.sum_over_users, r.mean_per_user);
}

}  // namespace smg
