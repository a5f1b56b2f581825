#include "smg/storage_game/cce_gap.hpp"

#include <algorithm>
#include <chrono>
#include <limits>

#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/lattice_evaluation.hpp"
#include "smg/storage_game/mdp_best_response.hpp"
#include "smg/storage_game/path_tree_evaluation.hpp"
#include "smg/util/error.hpp"
#include "smg/util/packet.hpp"

namespace smg {

std::string CceGapResult::method_name() const {
  return to_string(method) + (certificate ? " (exact)" : " (approximate)");
}

EmpiricalPlay::EmpiricalPlay(const StorageGame& game, const NashConvOptions& options)
    : game_(game), options_(options), method_(options.best_response) {
  if (method_ == BestResponseClass::Auto)
    method_ = game.tree_nodes(options.node_limit + 1) <= options.node_limit ? BestResponseClass::HistoryTree
                                                                            : BestResponseClass::MarkovMdp;
  values_.assign(game.classes(), 0.0);
  if (method_ == BestResponseClass::MarkovMdp)
    others_.assign(game.classes() * static_cast<std::size_t>(game.stages() * game.levels()), 0.0);
}

void EmpiricalPlay::add(const Policy& profile, double weight) {
  SMG_CHECK(weight > 0, "a mixture weight {} ≤ 0", weight);
  const std::size_t n = game_.classes();
  const double w = weight;
  if (method_ == BestResponseClass::HistoryTree) {
    // E[D_−i | path] of every node added in place; the values are exact.
    const PathTreeResult tree = evaluate_path_tree_adding_others(game_, profile, w, others_, options_.node_limit);
    for (std::size_t i = 0; i < n; ++i) values_[i] += w * tree.evaluation.values[i];
  } else {
    const LatticePass pass = lattice_pass(game_, profile);
    const std::size_t S = static_cast<std::size_t>(pass.stage_games);
    for (std::size_t i = 0; i < n; ++i) {
      values_[i] += w * pass.value(game_, i);
      for (int s = 0; s < pass.stage_games; ++s)
        others_[i * S + static_cast<std::size_t>(s)] += w * pass.others_mean(i, s);
    }
    certificate_ = certificate_ && demands_depend_only_on_stage(game_, profile);
  }
  ++profiles_;
  weight_ += w;
}

void EmpiricalPlay::save(PacketWriter& out) const {
  out.put(method_), out.put(profiles_), out.put(weight_), out.put(certificate_), out.put(values_), out.put(others_);
}

void EmpiricalPlay::restore(PacketReader& in) {
  BestResponseClass method{};
  std::vector<double> values, others;
  in.get(method), in.get(profiles_), in.get(weight_), in.get(certificate_), in.get(values), in.get(others);
  SMG_CHECK(method == method_ && values.size() == values_.size() && others.size() == others_.size(),
            "a journal's empirical play is of another class or game");
  values_ = std::move(values), others_ = std::move(others);
}

CceGapResult EmpiricalPlay::cce_gap() const {
  SMG_CHECK(profiles_ > 0, "the CCE gap of an empty mixture");
  const auto start = std::chrono::steady_clock::now();
  const std::size_t n = game_.classes();
  const double K = weight_;
  // The mixture's averages: E_k of the others' means (what the deviation plays against) and of the values.
  std::vector<double> average(others_.size());
  for (std::size_t j = 0; j < others_.size(); ++j) average[j] = others_[j] / K;
  CceGapResult r;
  r.profiles = profiles_;
  r.method = method_;
  r.certificate = method_ == BestResponseClass::HistoryTree || certificate_;
  if (method_ == BestResponseClass::HistoryTree) {
    r.deviation_values = path_tree_best_responses(game_, average, options_.node_limit);
  } else {
    PurePolicy best;
    r.deviation_values = mdp_best_responses(game_, average, best);
  }
  r.values.resize(n);
  double sum = 0, largest = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    r.values[i] = values_[i] / K;
    const double gain = r.deviation_values[i] - r.values[i];
    sum += game_.weight(i) * gain;
    largest = std::max(largest, gain);
  }
  r.sum_over_users = sum;
  r.mean_per_user = sum / static_cast<double>(game_.users());
  r.max_per_user = largest;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

CceGapResult cce_gap(const StorageGame& game, const std::vector<Policy>& profiles, const NashConvOptions& options) {
  return cce_gap(game, profiles, std::vector<double>(profiles.size(), 1.0), options);
}

CceGapResult cce_gap(const StorageGame& game, const std::vector<Policy>& profiles, const std::vector<double>& weights,
                     const NashConvOptions& options) {
  SMG_CHECK(weights.size() == profiles.size(), "{} weights for {} profiles", weights.size(), profiles.size());
  const auto start = std::chrono::steady_clock::now();
  EmpiricalPlay play(game, options);
  for (std::size_t k = 0; k < profiles.size(); ++k) play.add(profiles[k], weights[k]);
  CceGapResult r = play.cce_gap();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace smg
