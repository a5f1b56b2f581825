#pragma once
// The CCE gap of a correlated distribution (docs/model.md 2.6): the mixture of K joint profiles
// π¹..π^K with weights w_k (uniform by default; a no-regret run's empirical distribution of joint
// play, no_regret.hpp), a device that draws k with probability w_k / Σw and recommends π^k to
// every user. Per user i, with E_k the mixture's expectation,
//   gap_i = max_σ E_k[V_i(σ, π_−i^k)] − E_k[V_i(π^k)],
// σ a deviation fixed before the draw (not conditioned on the recommendation). The price is
// affine in total demand and, given the renewable path, a deviating user's storage is
// independent of the others' demand, so V_i(σ, π_−i) depends on π_−i only through
// E[D_−i | path], linearly: E_k[V_i(σ, π_−i^k)] = V_i(σ, average of those means), and the best σ
// is a best response to the average (docs/model.md 2.6). Reported as NashConv is: summed over
// users, the mean per user (sum / n), and the largest gap of a user. It may be negative: then
// every user strictly prefers following the recommendation to any fixed deviation. The best
// responses' class is NashConv's (nash_conv.hpp):
//   history tree  deviations over history-dependent strategies against E_k[E[D_−i | path]] per
//                 node of the path tree: exact, a certificate;
//   markov MDP    each class's MDP (docs/model.md 4.5) against E_k[m_−i^k(t, e)], values in the
//                 lattice model; exact when every profile's demands depend on (t, e) only.
// For K = 1 it is NashConv.

#include <cstdint>
#include <string>
#include <vector>

#include "smg/storage_game/nash_conv.hpp"
#include "smg/storage_game/storage_game.hpp"

namespace smg {

class PacketWriter;
class PacketReader;

struct CceGapResult {
  std::int64_t profiles = 0;                                  ///< K
  double sum_over_users = 0;                                  ///< Σ over users of gap_i
  double mean_per_user = 0;                                   ///< sum_over_users / n
  double max_per_user = 0;                                    ///< max over users of gap_i
  BestResponseClass method = BestResponseClass::HistoryTree;  ///< the class used
  bool certificate = true;                                    ///< exact (bounds every deviation of the class)
  std::vector<double> values;                                 ///< E_k[V_i(π^k)] of a member of class i
  std::vector<double> deviation_values;                       ///< max_σ E_k[V_i(σ, π_−i^k)], per class
  double seconds = 0;

  /// "history tree" / "markov MDP" plus "(exact)" or "(approximate)", as NashConvResult's.
  std::string method_name() const;
};

/// The mixture of the profiles added so far, kept as what its CCE gap needs (per class the
/// weighted sum of the values, per tree node or per stage game the weighted sum of E[D_−i]), so
/// a learning run adds one profile per iteration without storing it.
class EmpiricalPlay {
 public:
  /// The class is resolved now (Auto: the history tree when it has at most `node_limit` nodes).
  /// Throws smg::Error when the per-node sums would not fit in memory.
  EmpiricalPlay(const StorageGame& game, const NashConvOptions& options = {});
  /// One more joint profile π^k, with weight w_k > 0 (default 1: the uniform mixture).
  void add(const Policy& profile, double weight = 1);
  std::int64_t size() const { return profiles_; }
  BestResponseClass method() const { return method_; }
  /// The CCE gap of the mixture of the profiles added (at least one).
  CceGapResult cce_gap() const;
  /// The mixture's sums as bytes (util/packet.hpp), for a learning run's journal; `restore`
  /// reads them back into a mixture of the same game and class (InternalError otherwise).
  void save(PacketWriter& out) const;
  void restore(PacketReader& in);

 private:
  const StorageGame& game_;
  NashConvOptions options_;
  BestResponseClass method_;
  std::int64_t profiles_ = 0;
  double weight_ = 0;  ///< Σ_k w_k
  bool certificate_ = true;
  std::vector<double> values_;  ///< Σ_k w_k·V_i(π^k) per class
  std::vector<double> others_;  ///< Σ_k w_k·E[D_−i | node] (tree, node-major) or Σ_k w_k·m_−i(t, e) (class-major)
};

/// The CCE gap of the uniform mixture of `profiles` (at least one).
CceGapResult cce_gap(const StorageGame& game, const std::vector<Policy>& profiles, const NashConvOptions& options = {});
/// The same with weights (one per profile, > 0).
CceGapResult cce_gap(const StorageGame& game, const std::vector<Policy>& profiles, const std::vector<double>& weights,
                     const NashConvOptions& options = {});

}  // namespace smg
