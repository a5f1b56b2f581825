#include "smg/results/chain_json.hpp"

#include <cmath>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "smg/results/json_writer.hpp"

namespace smg {
namespace {

/// q̂(to | from) as the exact fraction it was estimated by: (count + λ) / (row total + L·λ).
std::string fraction(const ChainEstimate& e, std::size_t k, std::size_t from, std::size_t to) {
  const double lambda = e.smoothing.value_or(0.0);
  double total = 0;
  for (long c : e.counts[k][from]) total += static_cast<double>(c);
  const double L = static_cast<double>(e.levels.size());
  if (total + L * lambda == 0) return from == to ? "1/1" : "0/1";  // a filled row (fill_empty_rows)
  return fmt::format("{:.12g}/{:.12g}", static_cast<double>(e.counts[k][from][to]) + lambda, total + L * lambda);
}

std::string initial_fraction(const ChainEstimate& e, std::size_t l) {
  if (!e.empirical_initial) return fmt::format("1/{}", e.levels.size());
  const double lambda = e.smoothing.value_or(0.0);
  double total = 0;
  for (long c : e.initial_counts) total += static_cast<double>(c);
  return fmt::format("{:.12g}/{:.12g}", static_cast<double>(e.initial_counts[l]) + lambda,
                     total + static_cast<double>(e.levels.size()) * lambda);
}

std::string describe_levels(const ChainEstimate& e) {
  if (!e.auto_levels) return "given";
  return fmt::format("{} automatic, spaced by the mean absolute deviation {:.6g}", e.levels.size(),
                     e.mean_absolute_deviation);
}

/// A matrix as a JSON array of rows.
template <class Sink, class Rows>
void json_matrix(Sink& sink, const Rows& rows) {
  sink.begin_array();
  for (const auto& row : rows) json_array(sink, row);
  sink.end_array();
}

/// chain_json's document as calls on `sink` (results/json_writer.hpp): the counts, transition
/// matrices and replicates row by row (they grow with stages × levels² and replicates × stages).
template <class Sink>
void describe_chain(Sink& sink, const ChainEstimationReport& report, const Json& metadata) {
  const TimeSeries& s = report.series;
  const ReplicateMatrix& z = report.zeta;
  const ChainEstimate& e = report.estimate;
  sink.begin_object();
  sink.key("metadata");
  sink.value(metadata);
  sink.key("series");
  sink.value(Json{{"file", s.source},
                  {"rows", s.rows()},
                  {"blanks", s.blanks},
                  {"clipped_negatives", s.clipped_negatives},
                  {"most_negative", s.most_negative},
                  {"step_minutes", z.step_minutes}});
  sink.key("layout");
  sink.value(Json(layout_name(z.layout)));
  sink.key("from");
  sink.value(Json(z.from));
  sink.key("to");
  sink.value(Json(z.to));
  sink.key("scale");
  sink.value(Json(z.scale));
  sink.key("unit");
  sink.value(Json("kWh x scale"));
  sink.key("stages");
  json_array(sink, z.stage_labels);
  sink.key("forecast");
  json_array(sink, e.forecast);
  sink.key("levels");
  json_array(sink, e.levels);
  sink.key("auto_levels");
  sink.value(Json(e.auto_levels));
  sink.key("mean_absolute_deviation");
  sink.value(Json(e.mean_absolute_deviation));
  sink.key("per_stage");
  sink.value(Json(e.per_stage));
  sink.key("nonnegative_energy");
  sink.value(Json(e.nonnegative_energy));
  sink.key("smoothing");
  sink.value(e.smoothing ? Json(*e.smoothing) : Json(nullptr));
  // One matrix per step when per_stage, else the pooled one alone.
  const auto matrices = [&](const auto& per_step) {
    if (!e.per_stage) return json_matrix(sink, per_step[0]);
    sink.begin_array();
    for (const auto& m : per_step) json_matrix(sink, m);
    sink.end_array();
  };
  sink.key("counts");
  matrices(e.counts);
  sink.key("transition");
  matrices(e.transition);
  sink.key("filled_rows");
  sink.begin_array();
  for (const auto& [k, a] : e.filled_rows)
    sink.value(Json{{"step", e.per_stage ? Json(fmt::format("{} -> {}", k + 1, k + 2)) : Json("pooled")},
                    {"level", e.levels[a]}});
  sink.end_array();
  sink.key("initial_counts");
  json_array(sink, e.initial_counts);
  sink.key("initial");
  json_array(sink, e.initial);
  sink.key("replicates");
  sink.begin_array();
  for (int r = 0; r < z.replicates(); ++r) {
    sink.begin_object();
    sink.key("label");
    sink.value(Json(z.replicate_labels[r]));
    sink.key("values");
    json_array(sink, z.values[r]);
    sink.key("levels");
    sink.begin_array();
    for (int l : e.level_index[r]) sink.value(e.levels[l]);
    sink.end_array();
    sink.end_object();
  }
  sink.end_array();
  sink.key("skipped");
  sink.begin_array();
  for (const SkippedItem& item : z.skipped) sink.value(Json{{"label", item.label}, {"reason", item.reason}});
  sink.end_array();
  sink.end_object();
}

}  // namespace

Json chain_json(const ChainEstimationReport& report, const Json& metadata) {
  JsonBuilder doc;
  describe_chain(doc, report, metadata);
  return std::move(doc.result());
}

void write_chain_json(std::ostream& out, const ChainEstimationReport& report, const Json& metadata) {
  JsonWriter writer(out, 2);
  describe_chain(writer, report, metadata);
}

namespace {

// toml++'s layout of an array (toml_formatter.inl, toml++ 3), which `smg chain estimate --format
// toml` wrote when it built the whole document: "[ a, b ]" on one line unless the array's inline
// width plus 4 columns per level of indentation reaches 120; then one element a line, indented 4
// columns deeper, and "]" on a line of its own. The width: 3 for "[ ]", 2 more per element for
// ", ", a string's length plus its quotes, a nested array's own width; the count stops at 120.
constexpr std::size_t kTomlLineWidth = 120;
constexpr std::size_t kTomlIndentColumns = 4;

/// A string element as toml++ prints it (quotes, escapes).
void toml_string(std::ostream& out, const std::string& s) { out << toml::toml_formatter{toml::value<std::string>{s}}; }

/// An array of `n` elements at `indent`: `width` its inline width, `element(i, indent)` prints
/// element i at the indentation it is printed at.
template <class Element>
void toml_array(std::ostream& out, int indent, std::size_t n, std::size_t width, const Element& element) {
  if (n == 0) {
    out << "[]";
    return;
  }
  const bool multiline = width + kTomlIndentColumns * static_cast<std::size_t>(indent) >= kTomlLineWidth;
  const auto new_line = [&](int level) {
    out << '\n';
    for (int i = 0; i < level; ++i) out << "    ";
  };
  out << (multiline ? "[" : "[ ");
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) out << (multiline ? "," : ", ");
    if (multiline) new_line(indent + 1);
    element(i, multiline ? indent + 1 : indent);
  }
  if (multiline)
    new_line(indent);
  else
    out << ' ';
  out << ']';
}

/// The inline width of an array whose elements have the widths `width(i)`, counted as toml++
/// counts it (stopping at the line width).
template <class Width>
std::size_t toml_array_width(std::size_t n, const Width& width) {
  if (n == 0) return 2;  // "[]"
  std::size_t w = 3;
  for (std::size_t i = 0; i < n && w < kTomlLineWidth; ++i) w += width(i) + 2;
  return w;
}

/// toml++'s inline width of a float (toml_formatter_count_inline_columns: its sign, digits before
/// the point and ".0"), defined for every value: toml++ casts log10|x| to an unsigned number,
/// which is undefined below |x| = 0.1 (UBSan's report), so there it is taken as at 0.1.
std::size_t toml_float_width(double x) {
  if (x == 0) return 3;  // "0.0"
  std::size_t w = 2;     // ".0"
  if (x < 0) {
    ++w;
    x = -x;
  }
  const double digits = std::log10(x);
  return w + (digits > 0 ? static_cast<std::size_t>(digits) : 0) + 1;
}

/// An array of floats as toml++ prints it, each value by toml++'s own formatter.
void toml_floats(std::ostream& out, const std::vector<double>& values) {
  toml_array(out, 0, values.size(), toml_array_width(values.size(), [&](std::size_t i) {
               return toml_float_width(values[i]);
             }),
             [&](std::size_t i, int) { out << toml::toml_formatter{toml::value<double>{values[i]}}; });
}

/// The [renewables] table's transition matrices, written row by row: one L × L matrix of
/// fractions, or one per step when per_stage (they grow with stages × levels²).
void write_toml_transition(std::ostream& out, const ChainEstimate& e) {
  const std::size_t L = e.levels.size();
  const auto row_width = [&](std::size_t k, std::size_t a) {
    return toml_array_width(L, [&](std::size_t b) { return fraction(e, k, a, b).size() + 2; });
  };
  const auto matrix_width = [&](std::size_t k) {
    return toml_array_width(L, [&](std::size_t a) { return row_width(k, a); });
  };
  const auto matrix = [&](std::size_t k, int indent) {
    toml_array(out, indent, L, matrix_width(k), [&](std::size_t a, int row_indent) {
      toml_array(out, row_indent, L, row_width(k, a),
                 [&](std::size_t b, int) { toml_string(out, fraction(e, k, a, b)); });
    });
  };
  if (!e.per_stage) return matrix(0, 0);
  const std::size_t steps = e.counts.size();
  toml_array(out, 0, steps, toml_array_width(steps, matrix_width), matrix);
}

}  // namespace

void write_chain_toml(std::ostream& out, const ChainEstimationReport& report) {
  const ReplicateMatrix& z = report.zeta;
  const ChainEstimate& e = report.estimate;
  out << fmt::format("# Estimated by smg chain estimate from {} ({} layout, {}..{}, scale {:g}):\n",
                     report.series.source, layout_name(z.layout), z.from, z.to, z.scale);
  out << fmt::format("# {} replicates x {} stages, {} skipped; levels {}; {} transition matrix{}{}.\n", z.replicates(),
                     z.stages(), z.skipped.size(), describe_levels(e), e.per_stage ? "one" : "one pooled",
                     e.per_stage ? " per step" : "",
                     e.smoothing ? fmt::format(", add-{:g} smoothing", *e.smoothing) : ", no smoothing");
  if (!e.filled_rows.empty())
    out << fmt::format("# {} rows without observations set to stay at their level (probability 0 to be there).\n",
                       e.filled_rows.size());
  if (e.empirical_initial) out << "# initial: the levels' frequencies at stage 1.\n";
  out << "# Transition rows and columns follow the order of levels.\n";
  // The keys in toml++'s order (a table's keys sorted). The forecast (a number per stage) and the
  // levels are written as toml++ lays them out; initial (one fraction per level) is toml++'s own
  // array; the transition, levels² per step, is written row by row.
  toml::array initial;
  for (std::size_t l = 0; l < e.levels.size(); ++l) initial.push_back(initial_fraction(e, l));
  out << "[renewables]\nforecast = ";
  toml_floats(out, e.forecast);
  out << "\ninitial = " << toml::toml_formatter{initial};
  out << "\nlevels = ";
  toml_floats(out, e.levels);
  out << "\ntransition = ";
  write_toml_transition(out, e);
  out << "\n";
}

std::string chain_toml(const ChainEstimationReport& report) {
  std::ostringstream out;
  write_chain_toml(out, report);
  return std::move(out).str();
}

void write_chain_table(std::ostream& out, const ChainEstimationReport& report) {
  const TimeSeries& s = report.series;
  const ReplicateMatrix& z = report.zeta;
  const ChainEstimate& e = report.estimate;
  const std::size_t L = e.levels.size();
  out << fmt::format("series: {}: {} rows, {} blank, {} negative clipped to 0 (lowest {:.6g}), step {:g} min\n",
                     s.source, s.rows(), s.blanks, s.clipped_negatives, s.most_negative, z.step_minutes);
  out << fmt::format("layout: {}, {}..{}, scale {:g}: {} replicates x {} stages (value: kWh x scale)\n",
                     layout_name(z.layout), z.from, z.to, z.scale, z.replicates(), z.stages());
  out << fmt::format("skipped: {}\n", z.skipped.size());
  for (const SkippedItem& item : z.skipped) out << fmt::format("  {}: {}\n", item.label, item.reason);
  out << fmt::format("\n{:>8} {:>12}\n", "stage", "forecast");
  for (int t = 0; t < z.stages(); ++t) out << fmt::format("{:>8} {:>12.6g}\n", z.stage_labels[t], e.forecast[t]);
  out << fmt::format("\nlevels ({}):", describe_levels(e));
  for (double l : e.levels) out << fmt::format(" {:.6g}", l);
  out << "\n";
  for (std::size_t k = 0; k < e.counts.size(); ++k) {
    out << (e.per_stage ? fmt::format("\nstep {} -> {}\n", k + 1, k + 2)
                        : std::string("\ntransitions, pooled over every step\n"));
    out << fmt::format("{:>10}", "from \\ to");
    for (double l : e.levels) out << fmt::format(" {:>18.6g}", l);
    out << "\n";
    for (std::size_t a = 0; a < L; ++a) {
      out << fmt::format("{:>10.6g}", e.levels[a]);
      for (std::size_t b = 0; b < L; ++b)
        out << fmt::format(" {:>8} {:>9}", fmt::format("{}", e.counts[k][a][b]),
                           fmt::format("{:.4f}", e.transition[k][a][b]));
      out << "\n";
    }
  }
  if (!e.filled_rows.empty())
    out << fmt::format("\n{} rows without observations filled with q(w|w) = 1 (--empty-rows stay)\n",
                       e.filled_rows.size());
  out << "\ninitial:";
  for (double p : e.initial) out << fmt::format(" {:.4f}", p);
  out << (e.empirical_initial ? " (stage-1 frequencies)\n" : " (uniform)\n");
}

std::string chain_table(const ChainEstimationReport& report) {
  std::ostringstream out;
  write_chain_table(out, report);
  return std::move(out).str();
}

}  // namespace smg
