#pragma once
// The flat tariff on the storage game G1 (issue 21 §2, the bill constraint): every unit at the
// same price p̄ at every stage, for every user the storage game allows (utility tables,
// batteries with their physics, own generation). A flat price does not depend on D (a = 0,
// b = p̄), so no user's payoff depends on the others: each class faces a single-agent MDP over
// its own (t, e, b), and its best response is the Markov MDP best response against the
// constant price (storage_game/mdp_best_response.hpp; the others' demand does not enter). Its
// expected value and bill are the lattice evaluation of that pure policy
// (storage_game/lattice_evaluation.hpp), exact here whatever the policy: with a = 0 the
// lattice's coupling term Σ a·E[d_i]·m_−i is 0, so the values, bills and E[D | t, e] rest on
// no mean-field model (its `exact` flag, about the demands' variance, is as computed).
//   tie rule   at every state the lowest optimal action index (the smallest d, then the
//              smallest c), within the MDP's relative 1e-12 (mdp_best_response.hpp). For a
//              linear user without a battery or own generation this is flat_tariff.hpp's rule
//              (d = dmax if θ > p̄, else dmin; at θ = p̄ dmin), which the tests check.
// With linear utility and a battery the closed form of flat_tariff.hpp (batteries idle) can
// miss: a user who starts with stored energy and cannot consume all it buys plus that energy
// (cmax < dmax + b¹) buys less, and own generation above what it can consume does the same;
// so the storage game's bills always take this response.
//   revenue-neutral p̄   Σ Pr·P·D / Σ Pr·D of a storage-game equilibrium (its evaluation's
//                        expected revenue over its expected energy), as flat_tariff.hpp's for G2.

#include <cstdint>
#include <vector>

#include "smg/model/scenario.hpp"
#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/storage_game.hpp"

namespace smg {

/// The time-of-use rule of one block, stages 1..`stages` at `price`: the flat tariff as a rule.
PricingRule flat_tariff_rule(int stages, double price);

struct StorageFlatTariff {
  double price = 0;              ///< p̄
  PurePolicy policy;             ///< each class's best response, in the states of `flat_tariff_rule`'s game
  std::vector<double> values;    ///< per class: the MDP's optimal value of a member from p¹ and b¹
  ProfileEvaluation evaluation;  ///< the lattice evaluation of `policy`: per-class values and bills, stages
  std::vector<std::uint32_t> class_of;  ///< each user's class (StorageGame::user_classes), for group_bills
};

/// The users' response to a flat price p̄ > 0 in the storage game of `scenario` (its users,
/// chain, leader costs; its pricing rule is replaced by the flat one). Throws smg::Error
/// (key baseline.flat_price) if p̄ is not a finite positive number.
StorageFlatTariff storage_flat_tariff_response(const Scenario& scenario, double price);

/// Σ Pr·P·D / Σ Pr·D of an evaluated storage-game policy: evaluation.sales.revenue over the
/// expected energy Σ_s Pr(s)·E[D | s]. Throws smg::Error if the users buy nothing.
double revenue_neutral_flat_price(const ProfileEvaluation& evaluation);

}  // namespace smg
