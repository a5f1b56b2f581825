#include "smg/app/result_packets.hpp"

#include <cstring>
#include <limits>
#include <string>

#include "smg/storage_game/result_packets.hpp"
#include "smg/util/error.hpp"

namespace smg {
// Every struct field by field in its declaration order (util/packet.hpp: no padding byte is
// packed); numbers, enums and optionals and vectors of them by put/get.

void pack(PacketWriter& out, const TariffBlock& b) { out.put_fields(b.first_stage, b.last_stage, b.price); }
void unpack(PacketReader& in, TariffBlock& b) { in.get_fields(b.first_stage, b.last_stage, b.price); }

void pack(PacketWriter& out, const StageOutcome& s) {
  out.put_fields(s.t, s.level, s.omega, s.e, s.probability, s.a, s.b, s.total_demand, s.price, s.controllable,
                 s.potential, s.ne_gap);
}
void unpack(PacketReader& in, StageOutcome& s) {
  in.get_fields(s.t, s.level, s.omega, s.e, s.probability, s.a, s.b, s.total_demand, s.price, s.controllable,
                s.potential, s.ne_gap);
}

void pack(PacketWriter& out, const PricingGridPoint& p) {
  out.put_fields(p.alpha, p.beta, p.leader_payoff, p.ne_gap, p.feasible);
}
void unpack(PacketReader& in, PricingGridPoint& p) { in.get_fields(p.alpha, p.beta, p.leader_payoff, p.ne_gap, p.feasible); }

void pack(PacketWriter& out, const ExactStageOptimum& o) {
  out.put_fields(o.stage, o.alpha, o.beta, o.leader_payoff, o.upper_bound, o.attained, o.converged, o.boxes,
                 o.corner_solves);
}
void unpack(PacketReader& in, ExactStageOptimum& o) {
  in.get_fields(o.stage, o.alpha, o.beta, o.leader_payoff, o.upper_bound, o.attained, o.converged, o.boxes,
                o.corner_solves);
}

void pack(PacketWriter& out, const GameCceBand::Stage& s) {
  out.put_fields(s.t, s.level, s.probability, s.joint_actions, s.lowest, s.highest, s.pure_nash);
}
void unpack(PacketReader& in, GameCceBand::Stage& s) {
  in.get_fields(s.t, s.level, s.probability, s.joint_actions, s.lowest, s.highest, s.pure_nash);
}

void pack(PacketWriter& out, const NashConvOptions& o) { out.put_fields(o.best_response, o.node_limit); }
void unpack(PacketReader& in, NashConvOptions& o) { in.get_fields(o.best_response, o.node_limit); }

void pack(PacketWriter& out, const EvaluationOptions& o) {
  out.put_fields(o.method, o.node_limit, o.samples, o.relative_error, o.max_samples, o.seed);
}
void unpack(PacketReader& in, EvaluationOptions& o) {
  in.get_fields(o.method, o.node_limit, o.samples, o.relative_error, o.max_samples, o.seed);
}

void pack(PacketWriter& out, const ExactPricingOptions& o) {
  out.put_fields(o.alpha_low, o.alpha_high, o.beta_low, o.beta_high, o.tolerance, o.max_boxes);
}
void unpack(PacketReader& in, ExactPricingOptions& o) {
  in.get_fields(o.alpha_low, o.alpha_high, o.beta_low, o.beta_high, o.tolerance, o.max_boxes);
}

void pack(PacketWriter& out, const RefinedParameter& p) { out.put_fields(p.low, p.high, p.step); }
void unpack(PacketReader& in, RefinedParameter& p) { in.get_fields(p.low, p.high, p.step); }

void pack(PacketWriter& out, const RefinementOptions& o) {
  out.put_fields(o.method, o.alpha, o.beta, o.gamma1, o.gamma2, o.max_evaluations, o.relative_tolerance);
}
void unpack(PacketReader& in, RefinementOptions& o) {
  in.get_fields(o.method, o.alpha, o.beta, o.gamma1, o.gamma2, o.max_evaluations, o.relative_tolerance);
}

void pack(PacketWriter& out, const PricingGridEdge& e) {
  out.put_fields(e.alpha_low, e.alpha_high, e.beta_low, e.beta_high, e.alpha, e.beta);
}
void unpack(PacketReader& in, PricingGridEdge& e) {
  in.get_fields(e.alpha_low, e.alpha_high, e.beta_low, e.beta_high, e.alpha, e.beta);
}

void pack(PacketWriter& out, const TariffConstraints& c) {
  out.put_fields(c.revenue_min, c.revenue_max, c.bill_increase_max, c.price_cap, c.peak_cap);
}
void unpack(PacketReader& in, TariffConstraints& c) {
  in.get_fields(c.revenue_min, c.revenue_max, c.bill_increase_max, c.price_cap, c.peak_cap);
}

void pack(PacketWriter& out, const PricingRule& r) {
  out.put(r.alpha), out.put(r.beta), out.put(r.gamma1), out.put(r.gamma2), out.put(r.family);
  out.put(r.stage_alpha), out.put(r.stage_beta), out.put(r.stage_gamma1), out.put(r.stage_gamma2);
  out.put(r.blocks), out.put(r.table_a), out.put(r.table_b), out.put(r.threshold), out.put(r.alpha_high);
}
void unpack(PacketReader& in, PricingRule& r) {
  in.get(r.alpha), in.get(r.beta), in.get(r.gamma1), in.get(r.gamma2), in.get(r.family);
  in.get(r.stage_alpha), in.get(r.stage_beta), in.get(r.stage_gamma1), in.get(r.stage_gamma2);
  in.get(r.blocks), in.get(r.table_a), in.get(r.table_b), in.get(r.threshold), in.get(r.alpha_high);
}

void pack(PacketWriter& out, const FipTrace& f) {
  out.put(f.iterations), out.put(f.converged), out.put(f.updated_user), out.put(f.max_delta_v), out.put(f.delta_v);
  out.put(f.expected_potential), out.put(f.potential_sum), out.put(f.ne_gap);
}
void unpack(PacketReader& in, FipTrace& f) {
  in.get(f.iterations), in.get(f.converged), in.get(f.updated_user), in.get(f.max_delta_v), in.get(f.delta_v);
  in.get(f.expected_potential), in.get(f.potential_sum), in.get(f.ne_gap);
}

void pack(PacketWriter& out, const DemandGameSolution::StorageCertificate& c) {
  out.put(c.sum_over_users), out.put(c.mean_per_user), out.put(c.method);
}
void unpack(PacketReader& in, DemandGameSolution::StorageCertificate& c) {
  in.get(c.sum_over_users), in.get(c.mean_per_user), in.get(c.method);
}

void pack(PacketWriter& out, const DemandGameSolution& s) {
  SMG_CHECK(!s.profiles_shared(), "a solution whose profile is spread over processes is packed whole");
  pack(out, s.pricing);
  out.put(s.solver), out.put(s.selection), out.put(s.users), out.put(s.stages), out.put(s.levels);
  out.put(s.outcomes);
  // The profile as stored: its width (1, 2 or 4 bytes a demand), its shape and its bytes.
  out.put(s.demands.bytes_per_demand()), out.put(s.demands.stage_games()), out.put(s.demands.users());
  std::vector<std::byte> demands(s.demands.stage_games() * s.demands.users() * s.demands.bytes_per_demand());
  if (!demands.empty()) s.demands.visit([&](const auto* d) { std::memcpy(demands.data(), d, demands.size()); });
  out.put(demands);
  out.put(std::vector<double>(s.values.data(), s.values.data() + s.values.size()));
  out.put(s.ne_gap), out.put(s.expected_potential), out.put(s.leader_payoff);
  out.put(s.fip);
  out.put(s.storage_nashconv);
  out.put(s.seconds);
}
void unpack(PacketReader& in, DemandGameSolution& s) {
  unpack(in, s.pricing);
  in.get(s.solver), in.get(s.selection), in.get(s.users), in.get(s.stages), in.get(s.levels);
  in.get(s.outcomes);
  std::size_t width = 0, games = 0, users = 0;
  in.get(width), in.get(games), in.get(users);
  std::vector<std::byte> demands;
  in.get(demands);
  SMG_CHECK((width == 1 || width == 2 || width == 4) && demands.size() == games * users * width,
            "a packed profile of {} × {} demands of {} bytes holds {} bytes", games, users, width, demands.size());
  const std::int32_t largest = width == 1 ? 255 : width == 2 ? 65535 : std::numeric_limits<std::int32_t>::max();
  s.demands = games * users == 0 ? DemandProfile() : DemandProfile(games, users, largest);
  if (!demands.empty()) s.demands.visit([&](auto* d) { std::memcpy(d, demands.data(), demands.size()); });
  std::vector<double> values;
  in.get(values);
  s.values = LargeBuffer<double>(values.size());
  std::copy(values.begin(), values.end(), s.values.data());
  in.get(s.ne_gap), in.get(s.expected_potential), in.get(s.leader_payoff);
  in.get(s.fip);
  in.get(s.storage_nashconv);
  in.get(s.seconds);
  s.parts.clear();
  s.group = nullptr;
}

void pack(PacketWriter& out, const PricingSearchResult& r) {
  out.put(r.grid), out.put(r.best_index);
  out.put(r.best_solution);
  out.put(r.solver), out.put(r.seconds), out.put(r.best_checks), out.put(r.unconstrained_best_index);
  out.put(r.binding);
}
void unpack(PacketReader& in, PricingSearchResult& r) {
  in.get(r.grid), in.get(r.best_index);
  in.get(r.best_solution);
  in.get(r.solver), in.get(r.seconds), in.get(r.best_checks), in.get(r.unconstrained_best_index);
  in.get(r.binding);
}

void pack(PacketWriter& out, const FictitiousPlayOptions& o) {  // without `progress`
  out.put(o.iterations), out.put(o.variant), out.put(o.seed), out.put(o.policy_step_exponent);
  out.put(o.belief_step_exponent), out.put(o.step_offset), out.put(o.checkpoint_every), out.put(o.nashconv);
  out.put(o.nashconv_options), out.put(o.tracked), out.put(o.averaging), out.put(o.initial_policy.probability);
  out.put(o.initial_beliefs), out.put(o.time_limit), out.put(o.nashconv_tolerance);
}
void unpack(PacketReader& in, FictitiousPlayOptions& o) {
  in.get(o.iterations), in.get(o.variant), in.get(o.seed), in.get(o.policy_step_exponent);
  in.get(o.belief_step_exponent), in.get(o.step_offset), in.get(o.checkpoint_every), in.get(o.nashconv);
  in.get(o.nashconv_options), in.get(o.tracked), in.get(o.averaging), in.get(o.initial_policy.probability);
  in.get(o.initial_beliefs), in.get(o.time_limit), in.get(o.nashconv_tolerance);
}

void pack(PacketWriter& out, const MirrorDescentOptions& o) {
  out.put(o.iterations), out.put(o.learning_rate), out.put(o.checkpoint_every), out.put(o.nashconv);
  out.put(o.nashconv_options), out.put(o.nashconv_tolerance), out.put(o.tracked);
  out.put(o.initial_policy.probability);
}
void unpack(PacketReader& in, MirrorDescentOptions& o) {
  in.get(o.iterations), in.get(o.learning_rate), in.get(o.checkpoint_every), in.get(o.nashconv);
  in.get(o.nashconv_options), in.get(o.nashconv_tolerance), in.get(o.tracked);
  in.get(o.initial_policy.probability);
}

void pack(PacketWriter& out, const NoRegretOptions& o) {
  out.put(o.iterations), out.put(o.averaging), out.put(o.checkpoint_every), out.put(o.cce_gap);
  out.put(o.cce_gap_options), out.put(o.cce_gap_tolerance), out.put(o.tracked), out.put(o.initial_policy.probability);
}
void unpack(PacketReader& in, NoRegretOptions& o) {
  in.get(o.iterations), in.get(o.averaging), in.get(o.checkpoint_every), in.get(o.cce_gap);
  in.get(o.cce_gap_options), in.get(o.cce_gap_tolerance), in.get(o.tracked), in.get(o.initial_policy.probability);
}

void pack(PacketWriter& out, const NashConvResult& r) {
  out.put(r.sum_over_users), out.put(r.mean_per_user), out.put(r.method), out.put(r.certificate);
  out.put(r.values), out.put(r.best_response_values), out.put(r.seconds);
}
void unpack(PacketReader& in, NashConvResult& r) {
  in.get(r.sum_over_users), in.get(r.mean_per_user), in.get(r.method), in.get(r.certificate);
  in.get(r.values), in.get(r.best_response_values), in.get(r.seconds);
}

void pack(PacketWriter& out, const StorageEquilibrium& e) {
  pack(out, e.pricing);
  pack(out, e.learning);
  pack(out, e.evaluation);
  out.put(e.tree_certificate), out.put(e.checks);
}
void unpack(PacketReader& in, StorageEquilibrium& e) {
  unpack(in, e.pricing);
  unpack(in, e.learning);
  unpack(in, e.evaluation);
  in.get(e.tree_certificate), in.get(e.checks);
}

void pack(PacketWriter& out, const GroupBill& b) { out.put(b.group), out.put(b.users), out.put(b.total); }
void unpack(PacketReader& in, GroupBill& b) { in.get(b.group), in.get(b.users), in.get(b.total); }

void pack(PacketWriter& out, const StoragePricingOptions& o) {
  out.put(o.algorithm);
  pack(out, o.learning);
  pack(out, o.mirror_descent);
  pack(out, o.no_regret);
  out.put(o.evaluation), out.put(o.warm_start), out.put(o.warm_step_offset), out.put(o.constraints);
  out.put(o.flat_bills);
}
void unpack(PacketReader& in, StoragePricingOptions& o) {
  in.get(o.algorithm);
  unpack(in, o.learning);
  unpack(in, o.mirror_descent);
  unpack(in, o.no_regret);
  in.get(o.evaluation), in.get(o.warm_start), in.get(o.warm_step_offset), in.get(o.constraints);
  in.get(o.flat_bills);
}

void pack(PacketWriter& out, const StoragePricingResult& r) {
  out.put(r.grid.size());
  for (const StoragePricingPoint& p : r.grid) pack(out, p);
  out.put(r.best_index);
  pack(out, r.best);
  pack(out, r.options);
  out.put(r.iterations), out.put(r.seconds), out.put(r.unconstrained_best_index), out.put(r.binding);
}
void unpack(PacketReader& in, StoragePricingResult& r) {
  std::size_t points = 0;
  in.get(points);
  r.grid.clear();
  for (std::size_t k = 0; k < points; ++k) unpack(in, r.grid.emplace_back());
  in.get(r.best_index);
  unpack(in, r.best);
  unpack(in, r.options);
  in.get(r.iterations), in.get(r.seconds), in.get(r.unconstrained_best_index), in.get(r.binding);
}

void pack(PacketWriter& out, const RefinementEvaluation& e) {
  pack(out, e.pricing);
  out.put(e.value.leader_payoff), out.put(e.value.admissible), out.put(e.value.nashconv), out.put(e.value.slacks);
}
void unpack(PacketReader& in, RefinementEvaluation& e) {
  unpack(in, e.pricing);
  in.get(e.value.leader_payoff), in.get(e.value.admissible), in.get(e.value.nashconv), in.get(e.value.slacks);
}

void pack(PacketWriter& out, const RefinementResult& r) {
  out.put(r.method);
  pack(out, r.start);
  out.put(r.start_payoff);
  pack(out, r.best);
  out.put(r.best_payoff), out.put(r.improved), out.put(r.evaluations), out.put(r.stop_reason), out.put(r.trace);
}
void unpack(PacketReader& in, RefinementResult& r) {
  in.get(r.method);
  unpack(in, r.start);
  in.get(r.start_payoff);
  unpack(in, r.best);
  in.get(r.best_payoff), in.get(r.improved), in.get(r.evaluations), in.get(r.stop_reason), in.get(r.trace);
}

void pack(PacketWriter& out, const ExactPricingResult& r) {
  out.put(r.options);
  pack(out, r.best);
  out.put(r.supremum), out.put(r.leader_payoff), out.put(r.attained), out.put(r.converged), out.put(r.boxes);
  out.put(r.problems), out.put(r.tie_rule);
  pack(out, r.best_solution);
  out.put(r.seconds);
}
void unpack(PacketReader& in, ExactPricingResult& r) {
  in.get(r.options);
  unpack(in, r.best);
  in.get(r.supremum), in.get(r.leader_payoff), in.get(r.attained), in.get(r.converged), in.get(r.boxes);
  in.get(r.problems), in.get(r.tie_rule);
  unpack(in, r.best_solution);
  in.get(r.seconds);
}


void pack(PacketWriter& out, const DemandResponseIndicators& r) {
  out.put(r.expected_demand), out.put(r.expected_price), out.put(r.expected_renewable), out.put(r.peak_demand);
  out.put(r.peak_stage), out.put(r.average_demand), out.put(r.peak_to_average), out.put(r.energy);
  out.put(r.revenue), out.put(r.average_price), out.put(r.leader_payoff), out.put(r.users_value);
  out.put(r.surplus_renewable), out.put(r.controllable_energy), out.put(r.demand_spread);
  out.put(r.revenue_standard_error), out.put(r.surplus_standard_error), out.put(r.controllable_standard_error);
  out.put(r.bills);
}
void unpack(PacketReader& in, DemandResponseIndicators& r) {
  in.get(r.expected_demand), in.get(r.expected_price), in.get(r.expected_renewable), in.get(r.peak_demand);
  in.get(r.peak_stage), in.get(r.average_demand), in.get(r.peak_to_average), in.get(r.energy);
  in.get(r.revenue), in.get(r.average_price), in.get(r.leader_payoff), in.get(r.users_value);
  in.get(r.surplus_renewable), in.get(r.controllable_energy), in.get(r.demand_spread);
  in.get(r.revenue_standard_error), in.get(r.surplus_standard_error), in.get(r.controllable_standard_error);
  in.get(r.bills);
}

void pack(PacketWriter& out, const GameCceBand& b) {
  out.put(b.lowest), out.put(b.highest), out.put(b.pure_nash), out.put(b.stages), out.put(b.max_joint_actions);
  out.put(b.largest_joint_actions), out.put(b.seconds);
}
void unpack(PacketReader& in, GameCceBand& b) {
  in.get(b.lowest), in.get(b.highest), in.get(b.pure_nash), in.get(b.stages), in.get(b.max_joint_actions);
  in.get(b.largest_joint_actions), in.get(b.seconds);
}

namespace app {

void pack(PacketWriter& out, const PriceRefinement& r) {
  out.put(r.options);
  smg::pack(out, r.search);
  out.put(r.demand);
  out.put(r.storage);
  out.put(r.checks);
  out.put(r.bound);
}
void unpack(PacketReader& in, PriceRefinement& r) {
  in.get(r.options);
  smg::unpack(in, r.search);
  in.get(r.demand);
  in.get(r.storage);
  in.get(r.checks);
  in.get(r.bound);
}

void pack(PacketWriter& out, const TariffIndicators& t) {
  out.put(t.tariff), out.put(t.label);
  smg::pack(out, t.indicators);
  out.put(t.optimum.has_value());
  if (const auto& o = t.optimum) {
    out.put(o->supremum), out.put(o->attained), out.put(o->tie_rule), out.put(o->blocks);
    out.put(o->breakpoints), out.put(o->block_supremum), out.put(o->price_high);
  }
}
void unpack(PacketReader& in, TariffIndicators& t) {
  in.get(t.tariff), in.get(t.label);
  smg::unpack(in, t.indicators);
  bool has = false;
  in.get(has);
  t.optimum.reset();
  if (!has) return;
  TariffOptimum o;
  in.get(o.supremum), in.get(o.attained), in.get(o.tie_rule), in.get(o.blocks);
  in.get(o.breakpoints), in.get(o.block_supremum), in.get(o.price_high);
  t.optimum = std::move(o);
}

namespace {

// Every packet opens with its kind and the format's number, so that bytes of another kind (or of
// another build's format) are refused with a message rather than read as fields.
constexpr int kFormat = 1;

void put_header(PacketWriter& out, const std::string& kind) {
  out.put(kind);
  out.put(kFormat);
}

PacketReader open(std::span<const std::byte> bytes, const std::string& kind) {
  // The kind's length is read by hand first, so that bytes of another kind are refused by a
  // message, not by the reader's internal check.
  std::size_t length = 0;
  if (bytes.size() >= sizeof(length)) std::memcpy(&length, bytes.data(), sizeof(length));
  const std::string refused = fmt::format("not a packed {} (a pickle of another kind, or damaged)", kind);
  if (length != kind.size() || bytes.size() < sizeof(length) + length + sizeof(kFormat)) throw Error(refused);
  PacketReader in(bytes);
  std::string name;
  int format = 0;
  in.get(name);
  if (name != kind) throw Error(refused);
  in.get(format);
  if (format != kFormat)
    throw Error(fmt::format("a packed {} of format {}; this smg reads format {}", kind, format, kFormat));
  return in;
}

void close(const PacketReader& in, const std::string& kind) {
  SMG_CHECK(in.done(), "a packed {} has bytes left after its last field", kind);
}

}  // namespace

std::vector<std::byte> pack_price_result(const PriceResult& r) {
  PacketWriter out;
  put_header(out, "smg PriceResult");
  out.put(r.grid.alpha), out.put(r.grid.beta);
  smg::pack(out, r.search);
  out.put(r.lower.solver), out.put(r.lower.profiles), out.put(r.lower.certificate), out.put(r.lower.fip.seed);
  out.put(r.lower.fip.tolerance), out.put(r.lower.fip.max_iterations), out.put(r.lower.fip.record_delta_v);
  out.put(r.storage);
  out.put(r.edge);
  out.put(r.refinement);
  out.put(r.exact);
  out.put(r.without_storage), out.put(r.constraints), out.put(r.bills_flat_price), out.put(r.comparison);
  out.put(r.bound);
  out.put(r.bound_options);
  return out.bytes();
}

PriceResult unpack_price_result(std::span<const std::byte> bytes) {
  PacketReader in = open(bytes, "smg PriceResult");
  PriceResult r;
  in.get(r.grid.alpha), in.get(r.grid.beta);
  smg::unpack(in, r.search);
  in.get(r.lower.solver), in.get(r.lower.profiles), in.get(r.lower.certificate), in.get(r.lower.fip.seed);
  in.get(r.lower.fip.tolerance), in.get(r.lower.fip.max_iterations), in.get(r.lower.fip.record_delta_v);
  in.get(r.storage);
  in.get(r.edge);
  in.get(r.refinement);
  in.get(r.exact);
  in.get(r.without_storage), in.get(r.constraints), in.get(r.bills_flat_price), in.get(r.comparison);
  in.get(r.bound);
  in.get(r.bound_options);
  close(in, "smg PriceResult");
  return r;
}

std::vector<std::byte> pack_learn_result(const LearnResult& r) {
  PacketWriter out;
  put_header(out, "smg LearnResult");
  out.put(r.algorithm);
  smg::pack(out, r.learning);
  smg::pack(out, r.evaluation);
  out.put(r.seed);
  smg::pack(out, r.options);
  smg::pack(out, r.omd_options);
  smg::pack(out, r.cce_options);
  out.put(r.evaluation_options), out.put(r.tracked_classes), out.put(r.track_users);
  out.put(r.bound);
  out.put(r.bound_options);
  out.put(r.cce_band);
  return out.bytes();
}

LearnResult unpack_learn_result(std::span<const std::byte> bytes, StorageGame game) {
  PacketReader in = open(bytes, "smg LearnResult");
  // Every field but the game is read below.
  LearnResult r{std::move(game), {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}};
  in.get(r.algorithm);
  smg::unpack(in, r.learning);
  smg::unpack(in, r.evaluation);
  in.get(r.seed);
  smg::unpack(in, r.options);
  smg::unpack(in, r.omd_options);
  smg::unpack(in, r.cce_options);
  in.get(r.evaluation_options), in.get(r.tracked_classes), in.get(r.track_users);
  in.get(r.bound);
  in.get(r.bound_options);
  in.get(r.cce_band);
  close(in, "smg LearnResult");
  return r;
}

std::vector<std::byte> pack_evaluate_result(const EvaluateResult& r) {
  PacketWriter out;
  put_header(out, "smg EvaluateResult");
  smg::pack(out, r.evaluation);
  out.put(r.nashconv);
  out.put(r.options), out.put(r.nashconv_options);
  out.put(r.bound);
  out.put(r.bound_options);
  return out.bytes();
}

EvaluateResult unpack_evaluate_result(std::span<const std::byte> bytes) {
  PacketReader in = open(bytes, "smg EvaluateResult");
  EvaluateResult r;
  smg::unpack(in, r.evaluation);
  in.get(r.nashconv);
  in.get(r.options), in.get(r.nashconv_options);
  in.get(r.bound);
  in.get(r.bound_options);
  close(in, "smg EvaluateResult");
  return r;
}

}  // namespace app
}  // namespace smg
