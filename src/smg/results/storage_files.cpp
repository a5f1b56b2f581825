#include "smg/results/storage_files.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <istream>
#include <streambuf>

#include <fmt/format.h>
#include <fmt/ostream.h>

#include "smg/inputs/policy_reader.hpp"
#include "smg/results/atomic_file.hpp"
#include "smg/results/json_writer.hpp"
#include "smg/results/solution_table.hpp"
#include "smg/storage_game/lattice_evaluation.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

/// Classes whose values and policy the tables print.
constexpr std::size_t kTableClasses = kLearningTableClasses;

// The likeliest action at a state and its probability.
std::pair<StorageAction, double> top_action(const StorageGame& game, const Policy& policy, std::size_t i, int t, int l,
                                            int b) {
  const double* pi = policy.probability.data() + game.probability_index(i, t, l, b);
  int best = 0;
  for (int k = 1; k < game.action_count(i, t, l, b); ++k)
    if (pi[k] > pi[best]) best = k;
  return {game.action(i, t, l, b, best), pi[best]};
}

}  // namespace

Json stage_expectation_json(const RenewableChain& chain, const StageExpectation& s) {
  return Json{{"t", s.t + 1},    {"level", s.level + 1},         {"omega", chain.level(s.level)},
              {"e", s.e},        {"probability", s.probability}, {"total_demand", s.total_demand},
              {"price", s.price}};
}

namespace {

std::string member_count(std::int64_t count) { return count == 1 ? "1 user" : fmt::format("{} users", count); }

// One class's label in the tables: "class 3 (200 users)".
std::string class_label(const StorageGame& game, std::size_t i) {
  return fmt::format("class {:>4} ({})", i + 1, member_count(game.count(i)));
}

// Each document is written once, on a sink (results/json_writer.hpp): JsonWriter streams it,
// JsonBuilder builds it in memory.

template <class Sink>
void write_classes(Sink& out, const StorageGame& game) {
  out.begin_array();
  for (std::size_t i = 0; i < game.classes(); ++i) {
    out.begin_object();
    out.key("class");
    out.value(i + 1);
    out.key("count");
    out.value(game.count(i));
    out.key("first_user");
    out.value(game.first_user(i) + 1);
    if (game.linear_utility(i)) {
      out.key("theta");
      out.value(game.theta(i));
    } else {
      std::vector<double> h(static_cast<std::size_t>(game.cmax(i)) + 1);
      game.utility_table(i, h.data());
      out.key("utility");
      json_array(out, h);
    }
    out.key("dmin");
    out.value(game.dmin(i));
    out.key("dmax");
    out.value(game.dmax(i));
    out.key("bmax");
    out.value(game.bmax(i));
    out.key("cmax");
    out.value(game.cmax(i));
    out.key("initial_storage");
    out.value(game.initial_storage(i));
    out.end_object();
  }
  out.end_array();
}

template <class Sink>
void write_policy(Sink& out, const StorageGame& game, const PolicyBlocks& blocks, const Json& metadata) {
  out.begin_object();
  out.key("format");
  out.value("smg-policy");
  out.key("version");
  out.value(2);
  out.key("metadata");
  out.value(metadata);
  out.key("users");
  out.value(game.users());
  out.key("classes");
  out.value(game.classes());
  out.key("stages");
  out.value(game.stages());
  out.key("levels");
  json_array(out, game.chain().level_values());
  out.key("policy");
  out.begin_array();
  blocks.each([&](const PolicyBlock& block) {
  for (std::size_t i = block.first; i < block.last; ++i) {
    out.begin_object();
    out.key("class");
    out.value(i + 1);
    out.key("count");
    out.value(game.count(i));
    out.key("states");
    out.begin_array();
    for (int t = 0; t < game.stages(); ++t)
      for (int l = 0; l < game.levels(); ++l)
        for (int b = 0; b < game.storage_levels(i); ++b) {
          out.begin_object();
          out.key("t");
          out.value(t + 1);
          out.key("level");
          out.value(l + 1);
          out.key("b");
          out.value(b);
          out.key("actions");
          out.begin_array();
          const double* pi = block.at(game, i, t, l, b);
          for (int k = 0; k < game.action_count(i, t, l, b); ++k)
            if (pi[k] > 0) {
              const StorageAction a = game.action(i, t, l, b, k);
              out.begin_object();
              out.key("d");
              out.value(a.demand);
              out.key("c");
              out.value(a.consumption);
              out.key("p");
              out.value(pi[k]);
              out.end_object();
            }
          out.end_array();
          out.end_object();
        }
    out.end_array();
    out.end_object();
  }
  });
  out.end_array();
  out.end_object();
}

template <class Sink>
void write_evaluation(Sink& out, const StorageGame& game, const ProfileEvaluation& e) {
  out.begin_object();
  out.key("method");
  out.value(to_string(e.method));
  out.key("exact");
  out.value(e.exact);
  out.key("counts");
  out.begin_array();
  for (std::size_t i = 0; i < game.classes(); ++i) out.value(game.count(i));
  out.end_array();
  out.key("values");
  json_array(out, e.values);
  if (!e.exact) {
    out.key("value_standard_errors");
    json_array(out, e.value_standard_errors);
  }
  out.key("bills");  // a member's E[Σ_t P^t·d_i^t] per class
  json_array(out, e.bills);
  if (!e.exact) {
    out.key("bill_standard_errors");
    json_array(out, e.bill_standard_errors);
  }
  out.key("leader_payoff");
  out.value(e.leader_payoff ? Json(*e.leader_payoff) : Json(nullptr));
  if (e.leader_standard_error) {
    out.key("leader_standard_error");
    out.value(*e.leader_standard_error);
  }
  const auto sales = [](const SalesTotals& x) {
    return Json{{"revenue", x.revenue}, {"surplus", x.surplus}, {"controllable", x.controllable}, {"spread", x.spread}};
  };
  out.key("sales");
  out.value(sales(e.sales));
  if (e.sales_standard_errors) {
    out.key("sales_standard_errors");
    out.value(sales(*e.sales_standard_errors));
  }
  out.key(e.method == EvaluationMethod::MonteCarlo ? "samples" : "nodes");
  out.value(e.nodes);
  if (e.method == EvaluationMethod::MonteCarlo) {
    out.key("sampling");
    out.value(e.sampling.chosen ? Json{{"rule", "relative_error"},
                                       {"relative_error", e.sampling.relative_error},
                                       {"max_samples", e.sampling.max_samples},
                                       {"reached", e.sampling.reached}}
                                : Json{{"rule", "fixed"}});
  }
  out.key("stages");
  out.begin_array();
  for (const StageExpectation& s : e.stages) out.value(stage_expectation_json(game.chain(), s));
  out.end_array();
  out.end_object();
}

template <class Sink>
void write_nashconv(Sink& out, const NashConvResult& r) {
  const ReportedNashConv v = reported_nashconv(r);
  out.begin_object();
  out.key("sum_over_users");
  out.value(v.sum_over_users);
  out.key("mean_per_user");
  out.value(v.mean_per_user);
  out.key("method");
  out.value(r.method_name());
  out.key("certificate");
  out.value(r.certificate);
  out.key("values");
  json_array(out, r.values);
  out.key("best_response_values");
  json_array(out, r.best_response_values);
  out.end_object();
}

template <class Sink>
void write_nashconv_bound(Sink& out, const RelaxationBound& b) {
  const ReportedNashConv v = reported_nashconv(b.sum_over_users, b.mean_per_user);
  out.begin_object();
  out.key("kind");
  out.value("information relaxation");
  out.key("method");
  out.value(b.method_name());
  out.key("certificate");  // a proven bound; over sampled paths a statistical one (mean + 2·SE), as price.json's
  if (b.exact)
    out.value(true);
  else
    out.value("statistical");
  out.key("exact");
  out.value(b.exact);
  out.key("paths");
  out.value(b.paths);
  if (!b.exact) {
    out.key("seed");
    out.value(b.seed);
  }
  out.key("penalty");
  out.value(b.penalty);
  out.key("sum_over_users");
  out.value(v.sum_over_users);
  out.key("mean_per_user");
  out.value(v.mean_per_user);
  out.key("standard_error");
  out.value(b.standard_error);
  out.key("confidence_bound");
  out.value(v.mean_per_user + 2 * b.standard_error);
  out.key("confidence_level");
  out.value(b.exact ? 1.0 : kRelaxationConfidenceLevel);
  out.key("gains");
  json_array(out, b.gains);
  out.key("gain_standard_errors");
  json_array(out, b.gain_standard_errors);
  out.key("relaxed_values");
  json_array(out, b.relaxed_values);
  out.end_object();
}

// Opens a result document of `game`: metadata, scenario, users, classes (learn and evaluate).
template <class Sink>
void open_result(Sink& out, const Scenario& scenario, const StorageGame& game, const Json& metadata) {
  out.begin_object();
  out.key("metadata");
  out.value(metadata);
  out.key("scenario");
  out.value(scenario.name);
  out.key("users");
  out.value(game.users());
  out.key("classes");
  write_classes(out, game);
}

template <class Sink>
void write_learning(Sink& out, const Scenario& scenario, const StorageGame& game, const StorageLearning& result,
                    const ProfileEvaluation& final_values, const Json& metadata,
                    const std::optional<RelaxationBound>& bound, const std::optional<GameCceBand>& cce_band) {
  open_result(out, scenario, game, metadata);
  out.key("algorithm");
  out.value(result.solver);
  out.key("variant");
  out.value(result.variant);
  out.key("iterations");
  out.value(result.iterations);
  if (result.time_limit_reached) {
    out.key("time_limit_reached");
    out.value(true);
  }
  out.key("checkpoints");
  out.value(result.schedule);
  if (result.certificate == kCceGapCertificate) {
    out.key("certificate");
    out.value(result.certificate);
    out.key("cce_gap");
    out.begin_array();
    for (const CceGapPoint& p : result.cce_gap) {
      const ReportedNashConv v = reported_nashconv(p.sum_over_users, p.mean_per_user);
      out.value(Json{{"iteration", p.iteration},
                     {"sum_over_users", v.sum_over_users},
                     {"mean_per_user", v.mean_per_user},
                     {"max_per_user", p.max_per_user},
                     {"method", p.method}});
    }
    out.end_array();
  } else {
    out.key("nashconv");
    out.begin_array();
    for (const NashConvPoint& p : result.nashconv) {
      const ReportedNashConv v = reported_nashconv(p.sum_over_users, p.mean_per_user);
      out.value(Json{{"iteration", p.iteration},
                     {"sum_over_users", v.sum_over_users},
                     {"mean_per_user", v.mean_per_user},
                     {"method", p.method}});
    }
    out.end_array();
  }
  out.key("values");
  json_array(out, final_values.values);
  out.key("evaluation");
  write_evaluation(out, game, final_values);
  if (bound) {  // the final policy's NashConv bound, or the CCE gap's of the empirical play (cce)
    out.key(bound->bounds == kCceGapCertificate ? "cce_gap_bound" : "nashconv_bound");
    write_nashconv_bound(out, *bound);
  }
  if (cce_band) {
    out.key("cce_band");
    out.value(cce_band_json(game, *cce_band, final_values));
  }
  out.end_object();
}

template <class Sink>
void write_evaluate(Sink& out, const Scenario& scenario, const StorageGame& game, const ProfileEvaluation& e,
                    const std::optional<NashConvResult>& nc, const Json& metadata,
                    const std::optional<RelaxationBound>& bound) {
  open_result(out, scenario, game, metadata);
  out.key("evaluation");
  write_evaluation(out, game, e);
  out.key("values");
  json_array(out, e.values);
  out.key("nashconv");
  if (nc)
    write_nashconv(out, *nc);
  else
    out.value(Json(nullptr));
  if (bound) {
    out.key("nashconv_bound");
    write_nashconv_bound(out, *bound);
  }
  out.end_object();
}

// The document `write(sink)` describes, in memory.
template <class Write>
Json built(Write write) {
  JsonBuilder sink;
  write(sink);
  return std::move(sink.result());
}

}  // namespace

Json classes_json(const StorageGame& game) {
  return built([&](JsonBuilder& out) { write_classes(out, game); });
}

Json policy_json(const StorageGame& game, const Policy& policy, const Json& metadata) {
  return built([&](JsonBuilder& out) { write_policy(out, game, PolicyBlocks(game, policy), metadata); });
}

void write_policy_json(std::ostream& out, const StorageGame& game, const Policy& policy, const Json& metadata) {
  write_policy_json(out, game, PolicyBlocks(game, policy), metadata);
}

void write_policy_json(std::ostream& out, const StorageGame& game, const PolicyBlocks& blocks, const Json& metadata) {
  JsonWriter sink(out, 1);
  write_policy(sink, game, blocks, metadata);
  out << '\n';
}

Policy parse_policy(const std::string& text, const std::string& source, const StorageGame& game) {
  // The text as the stream read_policy reads, without a copy.
  struct TextBuffer : std::streambuf {
    explicit TextBuffer(const std::string& text) {
      char* begin = const_cast<char*>(text.data());  // only read
      setg(begin, begin, begin + text.size());
    }
  } buffer(text);
  std::istream in(&buffer);
  return read_policy(in, source, game);
}

Policy read_policy_file(const std::filesystem::path& file, const StorageGame& game, std::string* scenario_sha256) {
  return read_policy_file(file, game, 0, game.classes(), scenario_sha256);
}

Policy read_policy_file(const std::filesystem::path& file, const StorageGame& game, std::size_t first,
                        std::size_t last, std::string* scenario_sha256) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open the policy file ({})", file.string(), std::strerror(errno)));
  return read_policy(in, file.string(), game, first, last, scenario_sha256);
}

std::string evaluation_method_text(const ProfileEvaluation& e) {
  if (e.method != EvaluationMethod::MonteCarlo)
    return fmt::format("{} (exact), {} nodes", to_string(e.method), e.nodes);
  if (!e.sampling.chosen) return fmt::format("montecarlo (Monte Carlo estimate), {} sampled paths", e.nodes);
  return fmt::format(
      "montecarlo (Monte Carlo estimate), {} sampled paths, chosen for standard errors of U and of the "
      "mean value ≤ {:g} of them: {}",
      e.nodes, e.sampling.relative_error,
      e.sampling.reached ? "reached" : fmt::format("not reached at the cap of {}", e.sampling.max_samples));
}

Json evaluation_json(const StorageGame& game, const ProfileEvaluation& e) {
  return built([&](JsonBuilder& out) { write_evaluation(out, game, e); });
}

Json nashconv_json(const NashConvResult& r) {
  return built([&](JsonBuilder& out) { write_nashconv(out, r); });
}

Json nashconv_bound_json(const RelaxationBound& b) {
  return built([&](JsonBuilder& out) { write_nashconv_bound(out, b); });
}

std::string nashconv_bound_text(const StorageGame& game, const RelaxationBound& b) {
  const ReportedNashConv v = reported_nashconv(b.sum_over_users, b.mean_per_user);
  std::string out =
      b.exact ? fmt::format("{} bound ≤ {:.6g} per user, {:.6g} summed over users ({}; a certificate)\n", b.bounds,
                            v.mean_per_user, v.sum_over_users, b.method_name())
              : fmt::format(
                    "{} bound ≤ {:.6g} ± {:.2g} per user, {:.6g} summed over users ({}); mean + 2·SE = {:.6g}, "
                    "a one-sided bound at about 97.7 %\n",
                    b.bounds, v.mean_per_user, b.standard_error, v.sum_over_users, b.method_name(),
                    v.mean_per_user + 2 * b.standard_error);
  for (std::size_t i = 0; i < std::min(game.classes(), kTableClasses); ++i)
    out += b.exact ? fmt::format("  {}: gain ≤ {:.6g}\n", class_label(game, i), b.gains[i])
                   : fmt::format("  {}: gain ≤ {:.6g} ± {:.2g}\n", class_label(game, i), b.gains[i],
                                 b.gain_standard_errors[i]);
  return out;
}

namespace {

/// The largest E[D^t | e^t = e] over the stage games with Pr > 0.
double peak_demand(const ProfileEvaluation& e) {
  double peak = 0;
  for (const StageExpectation& s : e.stages)
    if (s.probability > 0) peak = std::max(peak, s.total_demand);
  return peak;
}

/// 1e-9 relative to the band's ends (the LPs' rounding).
double exact_tolerance(const GameCceBand& band) {
  return 1e-9 * std::max({1.0, std::abs(band.lowest), std::abs(band.highest)});
}

/// The tolerance of "U lies in the band": its Monte Carlo standard error's 2 SE, else exact_tolerance.
double band_tolerance(const GameCceBand& band, const ProfileEvaluation& learned) {
  return learned.leader_standard_error ? 2 * *learned.leader_standard_error : exact_tolerance(band);
}

}  // namespace

Json cce_band_json(const StorageGame& game, const GameCceBand& band, const ProfileEvaluation& learned) {
  Json stages = Json::array();
  for (const GameCceBand::Stage& s : band.stages)
    stages.push_back(Json{{"t", s.t + 1},
                          {"level", s.level + 1},
                          {"omega", game.chain().level(s.level)},
                          {"probability", s.probability},
                          {"joint_actions", s.joint_actions},
                          {"lowest", s.lowest},
                          {"highest", s.highest},
                          {"pure_nash", s.pure_nash ? Json(*s.pure_nash) : Json(nullptr)}});
  Json under{{"leader_payoff", learned.leader_payoff ? Json(*learned.leader_payoff) : Json(nullptr)},
             {"revenue", learned.sales.revenue},
             {"peak_demand", peak_demand(learned)},
             {"in_band", learned.leader_payoff ? Json(band.contains(*learned.leader_payoff,
                                                                     band_tolerance(band, learned)))
                                               : Json(nullptr)}};
  return Json{{"lowest", band.lowest},
              {"highest", band.highest},
              {"width", band.highest - band.lowest},
              {"pure_nash",
               Json{{"leader_payoff", band.pure_nash ? Json(*band.pure_nash) : Json(nullptr)},
                    {"method", "best-response dynamics on every stage game from the smallest joint action"},
                    {"in_band", band.pure_nash ? Json(band.contains(*band.pure_nash, exact_tolerance(band))) : Json(nullptr)}}},
              {"over", "per-stage CCEs: every stage game (t, e) plays a CCE of its own (docs/model.md 2.6)"},
              {"max_joint_actions", band.max_joint_actions},
              {"largest_joint_actions", band.largest_joint_actions},
              {"stages", std::move(stages)},
              {"under_the_cce", std::move(under)}};
}

std::string cce_band_text(const GameCceBand& band, const ProfileEvaluation& learned) {
  std::string out = fmt::format("CCE band of U over the per-stage CCEs: [{:.9g}, {:.9g}] (width {:.3g}, {} stage games, "
                                "at most {} joint actions)",
                                band.lowest, band.highest, band.highest - band.lowest, band.stages.size(),
                                band.largest_joint_actions);
  if (band.pure_nash) out += fmt::format("; a pure Nash equilibrium's U = {:.9g}", *band.pure_nash);
  if (learned.leader_payoff)
    out += fmt::format("; under the learned CCE U = {:.9g}, {}", *learned.leader_payoff,
                       band.contains(*learned.leader_payoff, band_tolerance(band, learned)) ? "in the band"
                                                                                              : "outside the band");
  return out + "\n";
}

Json learning_json(const Scenario& scenario, const StorageGame& game, const StorageLearning& result,
                   const ProfileEvaluation& final_values, const Json& metadata,
                   const std::optional<RelaxationBound>& bound, const std::optional<GameCceBand>& cce_band) {
  return built(
      [&](JsonBuilder& out) { write_learning(out, scenario, game, result, final_values, metadata, bound, cce_band); });
}

void write_learning_json(std::ostream& out, const Scenario& scenario, const StorageGame& game,
                         const StorageLearning& result, const ProfileEvaluation& final_values, const Json& metadata,
                         const std::optional<RelaxationBound>& bound, const std::optional<GameCceBand>& cce_band) {
  JsonWriter sink(out, 2);
  write_learning(sink, scenario, game, result, final_values, metadata, bound, cce_band);
  out << '\n';
}

void write_learning_table(std::ostream& out, const Scenario& scenario, const StorageGame& game,
                          const StorageLearning& result, const ProfileEvaluation& final_values,
                          const std::optional<RelaxationBound>& bound, const std::optional<GameCceBand>& cce_band) {
  out << scenario_heading(scenario);
  out << fmt::format("{} classes of identical users\n", game.classes());
  out << result.brief_report() + "\n";
  if (!result.cce_gap.empty()) {
    out << fmt::format(
        "CCE gap of the empirical distribution of joint play ({} checkpoints):\n{:>10} {:>14} {:>14} {:>14}  {}\n",
        result.schedule, "iteration", "per user", "sum over users", "largest", "best response");
    const std::vector<std::int64_t> shown = fictitious_play_checkpoints(result.iterations, 0);
    for (const CceGapPoint& p : result.cce_gap)
      if (std::find(shown.begin(), shown.end(), p.iteration) != shown.end()) {
        const ReportedNashConv v = reported_nashconv(p.sum_over_users, p.mean_per_user);
        out << fmt::format("{:>10} {:>14.6g} {:>14.6g} {:>14.6g}  {}\n", p.iteration, v.mean_per_user, v.sum_over_users,
                           p.max_per_user, p.method);
      }
  }
  if (!result.nashconv.empty()) {
    out << fmt::format("NashConv of the averaged policy ({} checkpoints):\n{:>10} {:>14} {:>14}  {}\n", result.schedule,
                       "iteration", "per user", "sum over users", "best response");
    // Log-spaced rows on stdout even when every iteration was recorded (all are in --out).
    const std::vector<std::int64_t> shown = fictitious_play_checkpoints(result.iterations, 0);
    for (const NashConvPoint& p : result.nashconv)
      if (std::find(shown.begin(), shown.end(), p.iteration) != shown.end()) {
        const ReportedNashConv v = reported_nashconv(p.sum_over_users, p.mean_per_user);
        out << fmt::format("{:>10} {:>14.6g} {:>14.6g}  {}\n", p.iteration, v.mean_per_user, v.sum_over_users,
                           p.method);
      }
  }
  const std::size_t shown = std::min(game.classes(), kTableClasses);
  out << fmt::format("values of the final policy ({}), per member of each class{}:\n",
                     evaluation_method_text(final_values),
                     game.classes() > kTableClasses ? fmt::format(" (first {} classes)", kTableClasses) : "");
  for (std::size_t i = 0; i < shown; ++i)
    out << (final_values.exact ? fmt::format("  {}: {:.6f}\n", class_label(game, i), final_values.values[i])
                               : fmt::format("  {}: {:.6f} ± {:.2g}\n", class_label(game, i), final_values.values[i],
                                             final_values.value_standard_errors[i]));
  out << fmt::format(
      "final policy: at the likeliest (level, b) of each stage t, the likeliest action (d, c) and its "
      "probability{}:\n",
      game.classes() > kTableClasses ? fmt::format(" (first {} classes)", kTableClasses) : "");
  for (std::size_t i = 0; i < shown; ++i) {
    out << fmt::format("  {}:", class_label(game, i));
    const std::vector<double> where = storage_distribution(game, result.policy, i);
    const int L = game.levels(), B = game.storage_levels(i);
    for (int t = 0; t < game.stages(); ++t) {
      int best = t * L * B;
      for (int j = t * L * B; j < (t + 1) * L * B; ++j)
        if (where[static_cast<std::size_t>(j)] > where[static_cast<std::size_t>(best)]) best = j;
      const int l = (best / B) % L, b = best % B;
      const auto [a, p] = top_action(game, result.policy, i, t, l, b);
      out << fmt::format("  t{} (omega {}, b {}): ({}, {}) {:.3f}", t + 1, game.chain().level(l), b, a.demand,
                         a.consumption, p);
    }
    out << "\n";
  }
  if (bound)
    out << (bound->bounds == kCceGapCertificate ? "empirical play's " : "final policy's ") +
               nashconv_bound_text(game, *bound);
  if (cce_band) out << cce_band_text(*cce_band, final_values);
}

namespace {

// Each per-class file of learn --out is one pass over the policy's blocks (policy_blocks.hpp),
// in the same order on every process: rank 0 writes the file as the blocks arrive, the others
// send theirs.
void write_policy_csv(std::ostream& out, const StorageGame& game, const PolicyBlocks& blocks) {
  fmt::print(out, "class,t,level,omega,b,d,c,probability\n");
  blocks.each([&](const PolicyBlock& block) {
    for (std::size_t i = block.first; i < block.last; ++i)
      for (int t = 0; t < game.stages(); ++t)
        for (int l = 0; l < game.levels(); ++l)
          for (int b = 0; b < game.storage_levels(i); ++b) {
            const double* pi = block.at(game, i, t, l, b);
            for (int k = 0; k < game.action_count(i, t, l, b); ++k)
              if (pi[k] > 0) {
                const StorageAction a = game.action(i, t, l, b, k);
                fmt::print(out, "{},{},{},{},{},{},{},{}\n", i + 1, t + 1, l + 1, game.chain().level(l), b, a.demand,
                           a.consumption, pi[k]);
              }
          }
  });
}

constexpr const char* kStorageProfileHeader =
    "class,count,bmax,t,level,omega,e,probability,soc,charge,discharge,lost,curtailed,generation,"
    "storage_cost,price,loss_value\n";

void write_storage_profile_rows(std::ostream& out, const StorageGame& game, const std::vector<StorageProfileRow>& rows) {
  for (const StorageProfileRow& r : rows)
    fmt::print(out, "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r.class_index + 1, game.count(r.class_index),
               game.bmax(r.class_index), r.t + 1, r.level + 1, game.chain().level(r.level), game.energy(r.t, r.level),
               r.probability, r.soc, r.charge, r.discharge, r.lost, r.curtailed, r.generation, r.storage_cost, r.price,
               r.loss_value);
}

void write_storage_profile_csv(std::ostream& out, const StorageGame& game, const PolicyBlocks& blocks,
                               const ProfileEvaluation& final_values) {
  out << kStorageProfileHeader;
  std::vector<StorageProfileRow> rows;
  blocks.each([&](const PolicyBlock& block) {
    rows.clear();
    add_storage_profile(game, block, final_values, rows);
    write_storage_profile_rows(out, game, rows);
  });
}

}  // namespace

void write_learning_files(const std::filesystem::path& target, const Scenario& scenario, const StorageGame& game,
                          const StorageLearning& result, const ProfileEvaluation& final_values, const Json& metadata,
                          const std::optional<RelaxationBound>& bound, const std::optional<GameCceBand>& cce_band) {
  SMG_CHECK(result.sharded || processes().root(), "process {} would write {} beside rank 0", processes().rank(),
            target.string());
  const PolicyBlocks blocks = policy_blocks(game, result);
  if (!blocks.reads()) {  // another process of a sharded run: its classes to rank 0, file by file
    blocks.each({});      // policy.json
    blocks.each({});      // policy.csv
    if (has_storage_profile(game)) blocks.each({});
    return;
  }
  OutputDirectory staged(target);
  const std::filesystem::path& dir = staged.path();
  write_file_atomically(dir / "learn.json", [&](std::ostream& out) {
    write_learning_json(out, scenario, game, result, final_values, metadata, bound, cce_band);
  });
  write_file_atomically(dir / "policy.json",
                        [&](std::ostream& out) { write_policy_json(out, game, blocks, metadata); });
  if (result.certificate == kCceGapCertificate)
    write_file_atomically(dir / "cce_gap.csv", [&](std::ostream& out) {
      fmt::print(out, "iteration,cce_gap_sum_over_users,cce_gap_mean_per_user,cce_gap_max_per_user,method\n");
      for (const CceGapPoint& p : result.cce_gap) {
        const ReportedNashConv v = reported_nashconv(p.sum_over_users, p.mean_per_user);
        fmt::print(out, "{},{},{},{},{}\n", p.iteration, v.sum_over_users, v.mean_per_user, p.max_per_user, p.method);
      }
    });
  else
    write_file_atomically(dir / "nashconv.csv", [&](std::ostream& out) {
      fmt::print(out, "iteration,nashconv_sum_over_users,nashconv_mean_per_user,method\n");
      for (const NashConvPoint& p : result.nashconv) {
        const ReportedNashConv v = reported_nashconv(p.sum_over_users, p.mean_per_user);
        fmt::print(out, "{},{},{},{}\n", p.iteration, v.sum_over_users, v.mean_per_user, p.method);
      }
    });
  write_file_atomically(dir / "classes.csv", [&](std::ostream& out) {
    // θ stays a number column: empty (NaN) for a class with a utility table, which `utility` names.
    fmt::print(out, "class,count,first_user,theta,utility,dmin,dmax,bmax,cmax,initial_storage,value\n");
    for (std::size_t i = 0; i < game.classes(); ++i)
      fmt::print(out, "{},{},{},{},{},{},{},{},{},{},{}\n", i + 1, game.count(i), game.first_user(i) + 1,
                 game.linear_utility(i) ? fmt::format("{:#}", game.theta(i)) : std::string(),
                 game.linear_utility(i) ? "linear" : "table", game.dmin(i), game.dmax(i), game.bmax(i), game.cmax(i),
                 game.initial_storage(i), final_values.values[i]);
  });
  write_file_atomically(dir / "action_probabilities.csv", [&](std::ostream& out) {
    fmt::print(out, "iteration,class,t,level,omega,b,d,c,probability\n");
    for (const ActionTrace& trace : result.traces)
      for (std::size_t k = 0; k < trace.probabilities.size(); ++k)
        for (std::size_t a = 0; a < trace.actions.size(); ++a)
          fmt::print(out, "{},{},{},{},{},{},{},{},{}\n", result.checkpoints[k], trace.state.class_index + 1,
                     trace.state.t + 1, trace.state.level + 1, game.chain().level(trace.state.level), trace.state.b,
                     trace.actions[a].demand, trace.actions[a].consumption, trace.probabilities[k][a]);
  });
  write_file_atomically(dir / "policy.csv", [&](std::ostream& out) { write_policy_csv(out, game, blocks); });
  if (has_storage_profile(game))
    write_file_atomically(dir / "storage_profile.csv",
                          [&](std::ostream& out) { write_storage_profile_csv(out, game, blocks, final_values); });
  staged.commit();
}

void write_storage_profile(const std::filesystem::path& file, const StorageGame& game,
                           const std::vector<StorageProfileRow>& rows) {
  write_file_atomically(file, [&](std::ostream& out) {
    out << kStorageProfileHeader;
    write_storage_profile_rows(out, game, rows);
  });
}

Json evaluate_json(const Scenario& scenario, const StorageGame& game, const ProfileEvaluation& e,
                   const std::optional<NashConvResult>& nc, const Json& metadata,
                   const std::optional<RelaxationBound>& bound) {
  return built([&](JsonBuilder& out) { write_evaluate(out, scenario, game, e, nc, metadata, bound); });
}

void write_evaluate_json(std::ostream& out, const Scenario& scenario, const StorageGame& game,
                         const ProfileEvaluation& e, const std::optional<NashConvResult>& nc, const Json& metadata,
                         const std::optional<RelaxationBound>& bound) {
  JsonWriter sink(out, 2);
  write_evaluate(sink, scenario, game, e, nc, metadata, bound);
  out << '\n';
}

void write_evaluate_table(std::ostream& out, const Scenario& scenario, const StorageGame& game,
                          const ProfileEvaluation& e, const std::optional<NashConvResult>& nc,
                          const std::optional<RelaxationBound>& bound) {
  out << scenario_heading(scenario);
  out << fmt::format("evaluation: {}; value V_i of a member of each of the {} classes\n", evaluation_method_text(e),
                     game.classes());
  for (std::size_t i = 0; i < std::min(game.classes(), kTableClasses); ++i)
    out << (e.exact ? fmt::format("  {}: V = {:.9g}\n", class_label(game, i), e.values[i])
                    : fmt::format("  {}: V = {:.9g} ± {:.2g}\n", class_label(game, i), e.values[i],
                                  e.value_standard_errors[i]));
  if (game.classes() > kTableClasses)
    out << fmt::format("  ({} more classes in --format json)\n", game.classes() - kTableClasses);
  if (e.leader_payoff)
    out << (e.leader_standard_error
                ? fmt::format("leader payoff U = {:.9g} ± {:.2g}\n", *e.leader_payoff, *e.leader_standard_error)
                : fmt::format("leader payoff U = {:.9g}\n", *e.leader_payoff));
  out << fmt::format("{:>4} {:>6} {:>8} {:>10} {:>8} {:>12} {:>10}\n", "t", "level", "omega", "e", "Pr(e)", "E[demand]",
                     "E[price]");
  for (const StageExpectation& s : e.stages)
    out << fmt::format("{:>4} {:>6} {:>8.6g} {:>10.6g} {:>8.4f} {:>12.6g} {:>10.6f}\n", s.t + 1, s.level + 1,
                       scenario.chain.level(s.level), s.e, s.probability, s.total_demand, s.price);
  if (nc) {
    const ReportedNashConv v = reported_nashconv(*nc);
    out << fmt::format("NashConv = {:.6g} per user, {:.6g} summed over users ({})\n", v.mean_per_user, v.sum_over_users,
                       nc->method_name());
  }
  if (bound) out << nashconv_bound_text(game, *bound);
}

}  // namespace smg
