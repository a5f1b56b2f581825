#pragma once
// NashConv(π) = (1/n)·Σ_i [V_i(BR_i(π_−i), π_−i) − V_i(π)] (SPEC 2.5, 4.6), with the best
// response class said in the result:
//   history tree  exact best responses over history-dependent strategies (actions may depend
//                 on the whole renewable path and the own storage) on the tree of path
//                 prefixes; it bounds every PMS deviation, so it is a certificate;
//   markov MDP    beyond the tree limit: each user's MDP (SPEC 4.5) with
//                 m_−i(t, e) = E[D_−i^t | e^t = e] from the lattice; gains are measured in
//                 that model. Exact, and a certificate, when every user's demand at (t, e)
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
  double value = 0;                                           ///< NashConv
  BestResponseClass method = BestResponseClass::HistoryTree;  ///< the class used
  bool certificate = true;                                    ///< the value bounds every PMS deviation (exact)
  std::vector<double> values;                                 ///< V_i(π) (Markov MDP: in the lattice model)
  std::vector<double> best_response_values;                   ///< V_i(BR_i, π_−i)
  double seconds = 0;

  /// "history tree" / "markov MDP" plus "(exact)" or "(approximate)".
  std::string method_name() const;
};

NashConvResult nash_conv(const StorageGame& game, const Policy& policy, const NashConvOptions& options = {});

/// NashConv of the lifted G2 equilibrium (SPEC 3.5) given its per-user demands d*(t, e)
/// (stage-major, DemandGameSolution::demands). The lifted demands depend on (t, e) only, so
/// the Markov MDP against the exact E[D_−i | e] is exact: a certificate, computed per user
/// in O(T·L·B·A) without storing a mixed policy (so it scales to large populations).
NashConvResult lifted_policy_nashconv(const StorageGame& game, const Population& users,
                                      const DemandGameSolution& solution);

}  // namespace smg
