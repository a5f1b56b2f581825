#include "smg/model/storage_physics.hpp"

#include <algorithm>
#include <cmath>

#include "smg/renewables/renewable_chain.hpp"
#include "smg/util/error.hpp"

namespace smg {

bool StoragePhysics::ideal_storage() const {
  return charge_efficiency == 1 && discharge_efficiency == 1 && standing_loss == 0 && charge_limit == kNoLimit &&
         discharge_limit == kNoLimit && throughput_cost == 0 && holding_cost == 0;
}

bool StoragePhysics::can_store(std::int32_t bmax, std::int32_t initial) const {
  return bmax > 0 && discharge_limit > kTolerance && (charge_limit > kTolerance || initial > 0);
}

double StoragePhysics::own_generation(int t, double e) const {
  if (generation_share) return *generation_share * std::max(e, 0.0);
  if (!generation.empty()) return generation[static_cast<std::size_t>(t)];
  return 0;
}

std::optional<StorageStep> StoragePhysics::step(std::int32_t b, std::int32_t bmax, std::int32_t d, std::int32_t c,
                                                double g) const {
  StorageStep s;
  const double kept = (1 - standing_loss) * b;  // (1 − λ)·b
  const double f = d + g - c;                   // net flow into the battery's terminal
  if (f > kTolerance) {
    const double room = (bmax - kept) / charge_efficiency;
    s.charge = std::min({f, charge_limit, room});
    s.curtailed = f - s.charge;
    if (s.curtailed > g + kTolerance) return std::nullopt;  // bought energy with nowhere to go
    s.curtailed = std::clamp(s.curtailed, 0.0, g);
  } else if (f < -kTolerance) {
    s.discharge = -f;
    if (s.discharge > discharge_limit + kTolerance || s.discharge / discharge_efficiency > kept + kTolerance)
      return std::nullopt;
  }
  s.next = std::clamp(kept + charge_efficiency * s.charge - s.discharge / discharge_efficiency, 0.0,
                      static_cast<double>(bmax));
  s.lost = (1 - charge_efficiency) * s.charge + (1 / discharge_efficiency - 1) * s.discharge + standing_loss * b;
  s.cost = throughput_cost * (s.charge + s.discharge) + holding_cost * b;
  return s;
}

StorageTransition StoragePhysics::round(double next, std::int32_t bmax) {
  const double nearest = std::round(next);
  if (std::abs(next - nearest) <= kTolerance) return {static_cast<std::int32_t>(nearest), 0.0};
  const double low = std::floor(next);
  SMG_CHECK(low >= 0 && low < bmax, "stored energy {} outside 0..{}", next, bmax);
  return {static_cast<std::int32_t>(low), next - low};
}

void StoragePhysics::validate(const std::string& group_key, std::int32_t bmax) const {
  auto key = [&](const char* name) { return group_key + "." + name; };
  auto check = [&](const char* name, double v, bool ok, const char* allowed) {
    if (!std::isfinite(v) && v != kNoLimit)
      throw Error(key(name), fmt::format("value {} is not allowed, must be a finite number", v));
    if (!ok) throw Error(key(name), fmt::format("value {} is not allowed, must be {}", v, allowed));
  };
  check("charge_efficiency", charge_efficiency, charge_efficiency > 0 && charge_efficiency <= 1,
        "in (0, 1] (stored energy rises by η_c per unit charged)");
  check("discharge_efficiency", discharge_efficiency, discharge_efficiency > 0 && discharge_efficiency <= 1,
        "in (0, 1] (stored energy falls by 1/η_d per unit delivered)");
  check("standing_loss", standing_loss, standing_loss >= 0 && standing_loss < 1,
        "in [0, 1) (the share of the stored energy lost per stage)");
  check("charge_limit", charge_limit, charge_limit >= 0, "≥ 0 (energy units per stage)");
  check("discharge_limit", discharge_limit, discharge_limit >= 0, "≥ 0 (energy units per stage)");
  check("throughput_cost", throughput_cost, throughput_cost >= 0 && std::isfinite(throughput_cost),
        "a finite number ≥ 0 (cost per unit charged or discharged)");
  check("holding_cost", holding_cost, holding_cost >= 0 && std::isfinite(holding_cost),
        "a finite number ≥ 0 (cost per stored unit per stage)");
  if (bmax == 0 && !ideal_storage()) {
    const char* name = charge_efficiency != 1        ? "charge_efficiency"
                       : discharge_efficiency != 1   ? "discharge_efficiency"
                       : standing_loss != 0          ? "standing_loss"
                       : charge_limit != kNoLimit    ? "charge_limit"
                       : discharge_limit != kNoLimit ? "discharge_limit"
                       : throughput_cost != 0        ? "throughput_cost"
                                                     : "holding_cost";
    throw Error(key(name), "is a battery key but this group has no storage (bmax = 0); remove it or give bmax > 0");
  }
  if (generation_share && !generation.empty())
    throw Error(key("generation"),
                "is given together with generation_share; give one: generation_share = κ (g = κ·e^t) or "
                "generation = [g¹, ..., g^T]");
  if (generation_share && !(std::isfinite(*generation_share) && *generation_share >= 0))
    throw Error(
        key("generation_share"),
        fmt::format("value {} is not allowed, must be a finite number ≥ 0 (own generation κ·e^t)", *generation_share));
  for (std::size_t t = 0; t < generation.size(); ++t)
    if (!(std::isfinite(generation[t]) && generation[t] >= 0))
      throw Error(fmt::format("{}[{}]", key("generation"), t),
                  fmt::format("value {} is not allowed, own generation must be a finite number ≥ 0", generation[t]));
}

void StoragePhysics::validate_generation(const std::string& group_key, const RenewableChain& chain) const {
  if (!has_generation()) return;
  for (int t = 0; t < chain.stages(); ++t)
    for (int l = 0; l < chain.levels(); ++l) {
      const double g = own_generation(t, chain.energy(t, l));
      if (g <= kMaxUnits) continue;
      const std::string key =
          generation_share ? group_key + ".generation_share" : fmt::format("{}.generation[{}]", group_key, t);
      throw Error(key, fmt::format("gives own generation g = {} units at stage {}, level {}: more than the limit of {} "
                                   "units (the limit of dmax, bmax and cmax); give the energies in a larger unit "
                                   "(e.g. MWh for kWh)",
                                   g, t + 1, chain.level(l), kMaxUnits));
    }
}

void StoragePhysics::validate_stages(const std::string& group_key, int stages) const {
  if (!generation.empty() && static_cast<int>(generation.size()) != stages)
    throw Error(group_key + ".generation",
                fmt::format("has {} values but the horizon has T = {} stages; give one value per stage",
                            generation.size(), stages));
}

}  // namespace smg
