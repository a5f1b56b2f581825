#pragma once
// The leader's price rule (docs/model.md 2.2 and "Price rules and the potential"). Every
// family gives, per stage game (t, ω), a price affine in total demand D,
//   P(D) = a(t, ω)·D + b(t, ω),
// so that the demand game G2 stays an exact potential game; the solvers read only (a, b).
//   study:        a = α/(n·e + γ1),     b = β/(e + γ2)          (one α, β, γ1, γ2)
//   per-stage:    a = α_t/(n·e + γ1_t), b = β_t/(e + γ2_t)      (hourly real-time pricing)
//   time-of-use:  a = 0,                b = the price of t's block (P independent of D)
//   affine-table: a = a[t][ω],          b = b[t][ω]             (any affine rule)
// and one family nonlinear in D (docs/model.md 3.3a), whose stage games are not exact potential games:
//   two-tier:     P(D) = b + a·D up to the threshold D*, b + a·D* + a_high·(D − D*) above it,
//                 a = α/(n·e + γ1), a_high = α_high/(n·e + γ1), b = β/(e + γ2). Its (a, b) are the lower
//                 tier's; solvers that read only (a, b) must first ask affine() (stage_price() is the
//                 whole price). With α_high = α it is affine and behaves exactly as the study rule.

#include <cstddef>
#include <string>
#include <vector>

#include "smg/model/two_tier_price.hpp"
#include "smg/util/enum_table.hpp"

namespace smg {

/// Slope a and intercept b of the stage price P = a·d + b at one renewable level.
struct StageCoefficients {
  double a = 0;
  double b = 0;
};

/// The families of price rules ([pricing] rule = ...).
enum class PriceRuleFamily { Study, PerStage, TimeOfUse, AffineTable, TwoTier };

inline constexpr EnumTable<PriceRuleFamily, 5> kPriceRuleFamilies{{{{PriceRuleFamily::Study, "study"},
                                                                    {PriceRuleFamily::PerStage, "per-stage"},
                                                                    {PriceRuleFamily::TimeOfUse, "time-of-use"},
                                                                    {PriceRuleFamily::AffineTable, "affine-table"},
                                                                    {PriceRuleFamily::TwoTier, "two-tier"}}}};

/// One block of a time-of-use tariff: stages first..last (1-based, inclusive) at one price.
struct TariffBlock {
  int first_stage = 1;
  int last_stage = 1;
  double price = 0;  ///< money per unit of energy, ≥ 0
};

struct PricingRule {
  // study (and the shared γ of per-stage); first, so that {α, β, γ1, γ2} builds a study rule:
  double alpha = 0;   ///< α > 0
  double beta = 0;    ///< β > 0
  double gamma1 = 1;  ///< γ1 > 0
  double gamma2 = 1;  ///< γ2 > 0
  PriceRuleFamily family = PriceRuleFamily::Study;
  // per-stage: one value per stage; γ lists empty means the shared gamma1, gamma2.
  std::vector<double> stage_alpha = {}, stage_beta = {}, stage_gamma1 = {}, stage_gamma2 = {};
  // time-of-use: blocks in stage order covering every stage once.
  std::vector<TariffBlock> blocks = {};
  // affine-table: a[t][l] (money per energy²) and b[t][l] (money per energy), stages × levels.
  std::vector<std::vector<double>> table_a = {}, table_b = {};
  // two-tier (with alpha, beta, gamma1, gamma2 as the study rule's):
  double threshold = 0;   ///< D*, total demand in units of energy, ≥ 0
  double alpha_high = 0;  ///< α_high > 0: the slope above D* is α_high/(n·e + γ1)

  /// a and b of stage game (t, l) (0-based stage and level index) at renewable energy e
  /// for n users. The study family's arithmetic is exactly α/(n·e + γ1), β/(e + γ2).
  StageCoefficients coefficients(int t, int l, double e, std::size_t n) const {
    switch (family) {
      case PriceRuleFamily::Study:
      case PriceRuleFamily::TwoTier:  // the lower tier's a and b
        break;
      case PriceRuleFamily::PerStage:
        return {stage_alpha[t] / (static_cast<double>(n) * e + gamma1_at(t)), stage_beta[t] / (e + gamma2_at(t))};
      case PriceRuleFamily::TimeOfUse:
        return {0.0, block_price(t)};
      case PriceRuleFamily::AffineTable:
        return {table_a[t][l], table_b[t][l]};
    }
    return {alpha / (static_cast<double>(n) * e + gamma1), beta / (e + gamma2)};
  }
  /// P(D) of stage game (t, l): a·D + b for an affine rule, the two-tier price otherwise.
  double price(double total_demand, int t, int l, double e, std::size_t n) const {
    if (!affine()) return stage_price(t, l, e, n).price(total_demand);
    const StageCoefficients c = coefficients(t, l, e, n);
    return c.a * total_demand + c.b;
  }
  /// The whole price of stage game (t, l) as a two-tier price: the two-tier family's
  /// (a, b, D*, a_high = α_high/(n·e + γ1)); for an affine rule (a, b, D* = +∞, a).
  TwoTierPrice stage_price(int t, int l, double e, std::size_t n) const;

  /// Whether every stage price is affine in D (P = a·D + b): every family but two-tier with
  /// α_high ≠ α. Only then is each stage game of G2 an exact potential game (docs/model.md 3.3a).
  bool affine() const { return family != PriceRuleFamily::TwoTier || alpha_high == alpha; }
  /// Throws smg::Error naming pricing.rule unless affine(): `what` needs an affine price
  /// (e.g. "the storage game G1", with `why` saying what breaks).
  void require_affine(const std::string& what, const std::string& why) const;

  /// γ1, γ2 of stage t (per-stage lists, else the shared values).
  double gamma1_at(int t) const { return stage_gamma1.empty() ? gamma1 : stage_gamma1[t]; }
  double gamma2_at(int t) const { return stage_gamma2.empty() ? gamma2 : stage_gamma2[t]; }
  /// The price of the time-of-use block holding stage t (0-based).
  double block_price(int t) const;

  /// Whether P depends on total demand (false for time-of-use: every user answers alone).
  bool depends_on_demand() const { return family != PriceRuleFamily::TimeOfUse; }
  /// Whether the leader's search over (α, β) applies: the study family, and two-tier (its lower
  /// tier's α, β; threshold and alpha_high stay the scenario's).
  bool searchable() const { return family == PriceRuleFamily::Study || family == PriceRuleFamily::TwoTier; }
  /// One line naming the family and its parameters, for tables and reports.
  std::string summary() const;
  /// The per-stage rule with the same prices as this study rule on a horizon of `stages`:
  /// α_t = α, β_t = β at every stage, γ1, γ2 shared (the same arithmetic, so the same bytes).
  /// Throws smg::Error naming pricing.rule for any other family.
  PricingRule as_per_stage(int stages) const;

  /// Throws smg::Error naming the key ("pricing.alpha", "pricing.blocks[1]", "pricing.a[2][0]", …)
  /// unless every parameter of the family is finite and in range and the lists are well formed.
  void validate() const;
  /// Also checks the shapes against a chain of `stages` × `levels` stage games (one α_t per
  /// stage, blocks covering 1..stages, tables stages × levels). Throws smg::Error.
  void validate_shape(int stages, int levels) const;
};

}  // namespace smg
