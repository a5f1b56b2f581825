#include "smg/model/pricing_rule.hpp"

#include <cmath>
#include <limits>

#include <fmt/ranges.h>

#include "smg/util/error.hpp"

namespace smg {
namespace {

void require_positive(const std::string& key, double value) {
  if (!std::isfinite(value) || value <= 0)
    throw Error(key, fmt::format("value {} is not allowed, must be a finite number > 0", value));
}

void require_non_negative(const std::string& key, double value, const char* what) {
  if (!std::isfinite(value) || value < 0)
    throw Error(key, fmt::format("value {} is not allowed, must be a finite number ≥ 0 ({})", value, what));
}

void require_length(const std::string& key, std::size_t size, int stages, const char* what) {
  if (size != static_cast<std::size_t>(stages))
    throw Error(key, fmt::format("has {} values, must have one {} per stage ({} stages)", size, what, stages));
}

void require_table_shape(const std::string& key, const std::vector<std::vector<double>>& table, int stages,
                         int levels) {
  if (table.size() != static_cast<std::size_t>(stages))
    throw Error(key, fmt::format("has {} rows, must have one row per stage ({} stages × {} levels)", table.size(),
                                 stages, levels));
  for (std::size_t t = 0; t < table.size(); ++t)
    if (table[t].size() != static_cast<std::size_t>(levels))
      throw Error(fmt::format("{}[{}]", key, t),
                  fmt::format("has {} values, must have one per renewable level ({} stages × {} levels)",
                              table[t].size(), stages, levels));
}

}  // namespace

double PricingRule::block_price(int t) const {
  for (const TariffBlock& b : blocks)
    if (t + 1 >= b.first_stage && t + 1 <= b.last_stage) return b.price;
  SMG_CHECK(false, "stage {} is in no time-of-use block", t + 1);
  return 0;
}

TwoTierPrice PricingRule::stage_price(int t, int l, double e, std::size_t n) const {
  const StageCoefficients c = coefficients(t, l, e, n);
  if (family != PriceRuleFamily::TwoTier) return {c.a, c.b, std::numeric_limits<double>::infinity(), c.a};
  return {c.a, c.b, threshold, alpha_high / (static_cast<double>(n) * e + gamma1)};
}

void PricingRule::require_affine(const std::string& what, const std::string& why) const {
  if (affine()) return;
  throw Error("pricing.rule",
              fmt::format("is \"{}\" with alpha_high = {} ≠ alpha = {}, a price nonlinear in total demand; {} needs a "
                          "price affine in demand ({}). It is not built for this rule: use rule = \"study\" (or "
                          "alpha_high = alpha), or solve the demand game without storage (smg solve with solver = "
                          "\"fip\")",
                          kPriceRuleFamilies.name(family), alpha_high, alpha, what, why));
}

void PricingRule::validate() const {
  switch (family) {
    case PriceRuleFamily::TwoTier: {
      const std::pair<const char*, double> parameters[] = {{"pricing.alpha", alpha},
                                                           {"pricing.beta", beta},
                                                           {"pricing.gamma1", gamma1},
                                                           {"pricing.gamma2", gamma2},
                                                           {"pricing.alpha_high", alpha_high}};
      for (const auto& [key, value] : parameters) require_positive(key, value);
      require_non_negative("pricing.threshold", threshold, "D*, the total demand where the higher slope starts");
      return;
    }
    case PriceRuleFamily::Study: {
      const std::pair<const char*, double> parameters[] = {
          {"pricing.alpha", alpha}, {"pricing.beta", beta}, {"pricing.gamma1", gamma1}, {"pricing.gamma2", gamma2}};
      for (const auto& [key, value] : parameters) require_positive(key, value);
      return;
    }
    case PriceRuleFamily::PerStage: {
      if (stage_alpha.empty()) throw Error("pricing.alpha", "is empty, must list one α_t > 0 per stage");
      if (stage_beta.size() != stage_alpha.size())
        throw Error("pricing.beta", fmt::format("has {} values, must have as many as pricing.alpha ({})",
                                                stage_beta.size(), stage_alpha.size()));
      const std::pair<const char*, const std::vector<double>*> lists[] = {{"pricing.alpha", &stage_alpha},
                                                                          {"pricing.beta", &stage_beta},
                                                                          {"pricing.gamma1", &stage_gamma1},
                                                                          {"pricing.gamma2", &stage_gamma2}};
      for (const auto& [key, values] : lists) {
        if (!values->empty() && values->size() != stage_alpha.size())
          throw Error(key, fmt::format("has {} values, must have one per stage as pricing.alpha ({})", values->size(),
                                       stage_alpha.size()));
        for (std::size_t t = 0; t < values->size(); ++t) require_positive(fmt::format("{}[{}]", key, t), (*values)[t]);
      }
      if (stage_gamma1.empty()) require_positive("pricing.gamma1", gamma1);
      if (stage_gamma2.empty()) require_positive("pricing.gamma2", gamma2);
      return;
    }
    case PriceRuleFamily::TimeOfUse: {
      if (blocks.empty())
        throw Error("pricing.blocks",
                    "is empty, must list [first_stage, last_stage, price] blocks covering every stage");
      int next = 1;
      for (std::size_t k = 0; k < blocks.size(); ++k) {
        const TariffBlock& b = blocks[k];
        const std::string key = fmt::format("pricing.blocks[{}]", k);
        if (b.first_stage > b.last_stage)
          throw Error(key, fmt::format("first stage {} is after last stage {}; a block is [first_stage, last_stage, "
                                       "price] with first_stage ≤ last_stage",
                                       b.first_stage, b.last_stage));
        if (b.first_stage != next)
          throw Error(key, fmt::format("starts at stage {}, must start at stage {}: blocks are in stage order, "
                                       "each starting where the previous one ended (no gap, no overlap)",
                                       b.first_stage, next));
        require_non_negative(key, b.price, "the block's price, money per unit of energy");
        next = b.last_stage + 1;
      }
      return;
    }
    case PriceRuleFamily::AffineTable: {
      if (table_a.empty()) throw Error("pricing.a", "is empty, must be a table of slopes a(t, ω) > 0, stages × levels");
      for (std::size_t t = 0; t < table_a.size(); ++t)
        for (std::size_t l = 0; l < table_a[t].size(); ++l)
          if (!std::isfinite(table_a[t][l]) || table_a[t][l] <= 0)
            throw Error(fmt::format("pricing.a[{}][{}]", t, l),
                        fmt::format("value {} is not allowed, must be a finite slope > 0 (money per unit² of energy; "
                                    "a price independent of demand is rule = \"time-of-use\")",
                                    table_a[t][l]));
      if (table_b.size() != table_a.size())
        throw Error("pricing.b",
                    fmt::format("has {} rows, must have as many as pricing.a ({})", table_b.size(), table_a.size()));
      for (std::size_t t = 0; t < table_b.size(); ++t) {
        if (table_b[t].size() != table_a[t].size())
          throw Error(fmt::format("pricing.b[{}]", t),
                      fmt::format("has {} values, must have as many as pricing.a[{}] ({})", table_b[t].size(), t,
                                  table_a[t].size()));
        for (std::size_t l = 0; l < table_b[t].size(); ++l)
          require_non_negative(fmt::format("pricing.b[{}][{}]", t, l), table_b[t][l],
                               "the intercept, money per unit of energy");
      }
      return;
    }
  }
}

void PricingRule::validate_shape(int stages, int levels) const {
  switch (family) {
    case PriceRuleFamily::Study:
    case PriceRuleFamily::TwoTier:
      return;
    case PriceRuleFamily::PerStage:
      require_length("pricing.alpha", stage_alpha.size(), stages, "α_t");
      require_length("pricing.beta", stage_beta.size(), stages, "β_t");
      if (!stage_gamma1.empty()) require_length("pricing.gamma1", stage_gamma1.size(), stages, "γ1_t");
      if (!stage_gamma2.empty()) require_length("pricing.gamma2", stage_gamma2.size(), stages, "γ2_t");
      return;
    case PriceRuleFamily::TimeOfUse:
      if (blocks.back().last_stage != stages)
        throw Error(fmt::format("pricing.blocks[{}]", blocks.size() - 1),
                    fmt::format("ends at stage {}, the last block must end at the last stage ({})",
                                blocks.back().last_stage, stages));
      return;
    case PriceRuleFamily::AffineTable:
      require_table_shape("pricing.a", table_a, stages, levels);
      require_table_shape("pricing.b", table_b, stages, levels);
      return;
  }
}

PricingRule PricingRule::as_per_stage(int stages) const {
  if (family != PriceRuleFamily::Study)
    throw Error("pricing.rule", fmt::format("is \"{}\"; only the study rule has a per-stage form with the same prices",
                                            kPriceRuleFamilies.name(family)));
  PricingRule p = *this;
  p.family = PriceRuleFamily::PerStage;
  p.stage_alpha.assign(static_cast<std::size_t>(stages), alpha);
  p.stage_beta.assign(static_cast<std::size_t>(stages), beta);
  return p;
}

std::string PricingRule::summary() const {
  auto list = [](const std::vector<double>& v) { return fmt::format("[{}]", fmt::join(v, ", ")); };
  switch (family) {
    case PriceRuleFamily::Study:
      break;
    case PriceRuleFamily::PerStage:
      return fmt::format("rule = per-stage, alpha = {}, beta = {}, gamma1 = {}, gamma2 = {}", list(stage_alpha),
                         list(stage_beta), stage_gamma1.empty() ? fmt::format("{}", gamma1) : list(stage_gamma1),
                         stage_gamma2.empty() ? fmt::format("{}", gamma2) : list(stage_gamma2));
    case PriceRuleFamily::TimeOfUse: {
      std::string out = "rule = time-of-use, blocks =";
      for (const TariffBlock& b : blocks)
        out += fmt::format(" [stages {}-{}: {}]", b.first_stage, b.last_stage, b.price);
      return out;
    }
    case PriceRuleFamily::TwoTier:
      return fmt::format(
          "rule = two-tier, alpha = {}, beta = {}, gamma1 = {}, gamma2 = {}, threshold = {}, "
          "alpha_high = {}",
          alpha, beta, gamma1, gamma2, threshold, alpha_high);
    case PriceRuleFamily::AffineTable:
      return fmt::format("rule = affine-table, {} stages × {} levels of (a, b)", table_a.size(),
                         table_a.empty() ? 0 : table_a[0].size());
  }
  return fmt::format("alpha = {}, beta = {}, gamma1 = {}, gamma2 = {}", alpha, beta, gamma1, gamma2);
}

}  // namespace smg
