#include "smg/storage_game/result_packets.hpp"

namespace smg {

// Every struct field by field (util/packet.hpp: no padding byte is packed).

void pack(PacketWriter& out, const TrackedState& s) { out.put_fields(s.class_index, s.t, s.level, s.b); }
void unpack(PacketReader& in, TrackedState& s) { in.get_fields(s.class_index, s.t, s.level, s.b); }

void pack(PacketWriter& out, const StageExpectation& s) {
  out.put_fields(s.t, s.level, s.e, s.probability, s.total_demand, s.price);
}
void unpack(PacketReader& in, StageExpectation& s) {
  in.get_fields(s.t, s.level, s.e, s.probability, s.total_demand, s.price);
}

void pack(PacketWriter& out, const SalesTotals& s) { out.put_fields(s.revenue, s.surplus, s.controllable, s.spread); }
void unpack(PacketReader& in, SalesTotals& s) { in.get_fields(s.revenue, s.surplus, s.controllable, s.spread); }

void pack(PacketWriter& out, const MonteCarloSampling& s) {
  out.put_fields(s.chosen, s.relative_error, s.max_samples, s.reached);
}
void unpack(PacketReader& in, MonteCarloSampling& s) {
  in.get_fields(s.chosen, s.relative_error, s.max_samples, s.reached);
}

void pack(PacketWriter& out, const NashConvPoint& p) {
  out.put(p.iteration), out.put(p.sum_over_users), out.put(p.mean_per_user), out.put(p.method);
  out.put(p.certificate);
}
void unpack(PacketReader& in, NashConvPoint& p) {
  in.get(p.iteration), in.get(p.sum_over_users), in.get(p.mean_per_user), in.get(p.method);
  in.get(p.certificate);
}

void pack(PacketWriter& out, const CceGapPoint& p) {
  out.put(p.iteration), out.put(p.sum_over_users), out.put(p.mean_per_user), out.put(p.max_per_user);
  out.put(p.method), out.put(p.certificate);
}
void unpack(PacketReader& in, CceGapPoint& p) {
  in.get(p.iteration), in.get(p.sum_over_users), in.get(p.mean_per_user), in.get(p.max_per_user);
  in.get(p.method), in.get(p.certificate);
}

void pack(PacketWriter& out, const ActionTrace& trace) {
  out.put(trace.state), out.put(trace.actions), out.put(trace.probabilities);
}
void unpack(PacketReader& in, ActionTrace& trace) {
  in.get(trace.state), in.get(trace.actions), in.get(trace.probabilities);
}

void pack(PacketWriter& out, const RelaxationBound& b) {
  out.put(b.gains), out.put(b.gain_standard_errors), out.put(b.relaxed_values), out.put(b.values);
  out.put(b.sum_over_users), out.put(b.mean_per_user), out.put(b.standard_error), out.put(b.paths);
  out.put(b.seed), out.put(b.exact), out.put(b.penalty), out.put(b.bounds), out.put(b.seconds);
}
void unpack(PacketReader& in, RelaxationBound& b) {
  in.get(b.gains), in.get(b.gain_standard_errors), in.get(b.relaxed_values), in.get(b.values);
  in.get(b.sum_over_users), in.get(b.mean_per_user), in.get(b.standard_error), in.get(b.paths);
  in.get(b.seed), in.get(b.exact), in.get(b.penalty), in.get(b.bounds), in.get(b.seconds);
}

void pack(PacketWriter& out, const StorageLearning& l) {
  out.put(l.algorithm), out.put(l.solver), out.put(l.variant), out.put(l.iterations), out.put(l.converged);
  out.put(l.time_limit_reached), out.put(l.policy.probability), out.put(l.beliefs), out.put(l.checkpoints);
  out.put(l.schedule), out.put(l.nashconv), out.put(l.certificate), out.put(l.cce_gap), out.put(l.cce_gap_bound), out.put(l.traces);
  out.put(l.sharded), out.put(l.first_class), out.put(l.last_class);
  out.put(l.seconds), out.put(l.nashconv_seconds);
}
void unpack(PacketReader& in, StorageLearning& l) {
  in.get(l.algorithm), in.get(l.solver), in.get(l.variant), in.get(l.iterations), in.get(l.converged);
  in.get(l.time_limit_reached), in.get(l.policy.probability), in.get(l.beliefs), in.get(l.checkpoints);
  in.get(l.schedule), in.get(l.nashconv), in.get(l.certificate), in.get(l.cce_gap), in.get(l.cce_gap_bound), in.get(l.traces);
  in.get(l.sharded), in.get(l.first_class), in.get(l.last_class);
  in.get(l.seconds), in.get(l.nashconv_seconds);
}

void pack(PacketWriter& out, const ProfileEvaluation& e) {
  out.put(e.method), out.put(e.exact), out.put(e.values), out.put(e.value_standard_errors), out.put(e.bills);
  out.put(e.bill_standard_errors);
  out.put(e.leader_payoff), out.put(e.leader_standard_error), out.put(e.stages), out.put(e.sales);
  out.put(e.sales_standard_errors), out.put(e.nodes), out.put(e.sampling), out.put(e.seconds);
}
void unpack(PacketReader& in, ProfileEvaluation& e) {
  in.get(e.method), in.get(e.exact), in.get(e.values), in.get(e.value_standard_errors), in.get(e.bills);
  in.get(e.bill_standard_errors);
  in.get(e.leader_payoff), in.get(e.leader_standard_error), in.get(e.stages), in.get(e.sales);
  in.get(e.sales_standard_errors), in.get(e.nodes), in.get(e.sampling), in.get(e.seconds);
}

}  // namespace smg
