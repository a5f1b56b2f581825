#pragma once
// Renewable ("uncontrollable") generation as an exogenous Markov chain (docs/model.md 2.1):
// e^t = ê^t + ω^t, ω^t ∈ Ω (one list of levels for every stage), q̂^t(ω'|ω) for
// t = 1..T-1 (one matrix shared by every transition, or one per transition), p¹ over Ω.
// Stages are 0-based here (t = 0..T-1); writers print them 1-based as the spec does.

#include <cstddef>
#include <vector>

namespace smg {

using Matrix = std::vector<std::vector<double>>;

class RenewableChain {
 public:
  RenewableChain() = default;
  /// `transitions`: one L×L matrix for every step, or T−1 of them. `initial`: p¹; empty
  /// means uniform. Throws smg::Error (keys "renewables.forecast[2]", …) if the lengths
  /// disagree, a value is not finite, a row is not a distribution (±1e-9) or a reachable
  /// e^t is negative.
  RenewableChain(std::vector<double> forecast, std::vector<double> levels, std::vector<Matrix> transitions,
                 std::vector<double> initial = {});

  int stages() const { return static_cast<int>(forecast_.size()); }
  int levels() const { return static_cast<int>(levels_.size()); }
  /// Number of (t, ω) stage games: T·L. Stage index s = t·L + l.
  int stage_games() const { return stages() * levels(); }

  double forecast(int t) const { return forecast_[t]; }
  double level(int l) const { return levels_[l]; }
  const std::vector<double>& level_values() const { return levels_; }
  const std::vector<double>& initial() const { return initial_; }
  /// e^t = ê^t + ω_l.
  double energy(int t, int l) const { return forecast_[t] + levels_[l]; }
  /// q̂(ω_to | ω_from) on the step from stage t to stage t+1 (0 ≤ t < T−1).
  double transition(int t, int from, int to) const { return transitions_[transitions_.size() == 1 ? 0 : t][from][to]; }
  bool shared_transition() const { return transitions_.size() == 1; }
  const std::vector<Matrix>& transitions() const { return transitions_; }

  /// Pr(ω^t = ω_l) from p¹, flat over s = t·L + l; every stage sums to 1.
  std::vector<double> reach_probabilities() const;
  /// Pr(ω^t = ω_l | ω¹ = ω_{l1}).
  std::vector<double> reach_probabilities_from(int l1) const;
  /// Pr(ω^t = ·) for a given distribution over ω¹.
  std::vector<double> reach_probabilities(const std::vector<double>& first) const;

 private:
  std::vector<double> forecast_;
  std::vector<double> levels_;
  std::vector<Matrix> transitions_;
  std::vector<double> initial_;
};

}  // namespace smg
