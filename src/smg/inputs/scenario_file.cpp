#include "smg/inputs/scenario_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include <toml++/toml.h>

#include "smg/demand_game/demand_game_solution.hpp"
#include "smg/demand_game/demand_profile.hpp"
#include "smg/util/edit_distance.hpp"
#include "smg/util/error.hpp"
#include "smg/util/memory_budget.hpp"
#include "smg/util/sha256.hpp"
#include "smg/util/text_file.hpp"

namespace smg {
namespace {

// Input limits, far above any real scenario (the bundled ones are a few KB, nest 3 deep and
// have 2-part keys), checked before toml++ sees the text: it recurses per nesting level and
// per dotted-key part, so hostile input must not reach it.
constexpr std::uint64_t kMaxScenarioBytes = std::uint64_t{64} << 20;
constexpr std::size_t kMaxScenarioLine = std::size_t{16} << 20;
// What toml++'s document takes per byte of TOML at the densest a file can be: dotted keys of
// one-letter parts ("k.a.a.a…=0"), a table of about 230 bytes per 2 bytes of text; an array of
// empty inline tables takes 40, of one-digit numbers 37, a forecast of numbers 8-15. Measured
// by peak RSS (bench/README.md "Memory of large results"); checked before the file is read.
constexpr ParseCost kScenarioParseCost{"scenario file", 105,
                                       "use a smaller scenario (fewer stages in renewables.forecast, fewer values) or "
                                       "a larger memory limit"};
constexpr int kMaxNesting = 32;   // arrays and inline tables inside one another
constexpr int kMaxKeyParts = 32;  // parts of one dotted key, a.b.c…

/// Scans the text as TOML's lexer would (strings, comments) and refuses nesting deeper than
/// kMaxNesting or a dotted key of more than kMaxKeyParts parts, naming the line.
void check_toml_structure(std::string_view text, const std::string& source) {
  std::size_t line = 1;
  int depth = 0, dots = 0;
  auto fail = [&](const std::string& what) { throw Error(fmt::format("{}:{}: {}", source, line, what)); };
  auto bare = [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
           c == '+' || c == ' ' || c == '\t';
  };
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n; ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      dots = 0;
    } else if (c == '#') {
      while (i + 1 < n && text[i + 1] != '\n') ++i;
    } else if (c == '"' || c == '\'') {
      // A string (a value or a quoted key part): skip it, counting its lines.
      const std::string_view three = c == '"' ? R"(""")" : "'''";
      const bool multi = text.substr(i, 3) == three;
      const bool escapes = c == '"';
      i += multi ? 3 : 1;
      for (; i < n; ++i) {
        if (escapes && text[i] == '\\') {
          ++i;
          if (i < n && text[i] == '\n') ++line;
        } else if (text[i] == '\n') {
          ++line;
          if (!multi) break;  // not valid TOML; toml++ says so
        } else if (multi ? text.substr(i, 3) == three : text[i] == c) {
          if (multi) i += 2;
          break;
        }
      }
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxNesting)
        fail(fmt::format("arrays and tables nest more than {} deep, more than any scenario needs (at most 4)",
                         kMaxNesting));
    } else if (c == ']' || c == '}') {
      depth = std::max(0, depth - 1);
      dots = 0;
    } else if (c == '.') {
      if (++dots >= kMaxKeyParts)
        fail(
            fmt::format("a dotted key has more than {} parts, more than any scenario needs (at most 3)", kMaxKeyParts));
    } else if (!bare(c)) {
      dots = 0;
    }
  }
}

// Bytes a solve may need per user beyond the population itself: the value, the sorted θ
// copy and slack, plus one demand per stage game (DemandProfile::bytes_per_demand).
constexpr std::uint64_t kBytesPerUserExtra = 3 * sizeof(double);
// Bytes a solve needs per stage game whatever the users: its outcome (StageOutcome) and its
// price coefficients (demand_game/demand_game_solver.cpp), with the chain's energy, reach
// probability and transition row (about 150 bytes). summary.json and price.json are streamed:
// nothing per stage game for them.
constexpr std::uint64_t kBytesPerStageGame = sizeof(StageOutcome) + sizeof(StageCoefficients) + 4 * sizeof(double);

std::string join(std::initializer_list<std::string_view> words) {
  std::string out;
  for (std::string_view w : words) out += (out.empty() ? "" : ", ") + std::string(w);
  return out;
}

std::string type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a floating-point number";
    case toml::node_type::boolean:
      return "a boolean";
    default:
      return "a date or time";
  }
}

/// Rejects any key of `table` not in `allowed`, suggesting the closest allowed key.
void check_keys(const toml::table& table, const std::string& path, std::initializer_list<std::string_view> allowed) {
  for (auto&& [key, node] : table) {
    const std::string_view name = key.str();
    if (std::find(allowed.begin(), allowed.end(), name) != allowed.end()) continue;
    std::string_view closest;
    std::size_t best = 3;
    for (std::string_view a : allowed)
      if (const std::size_t d = edit_distance(name, a); d < best) best = d, closest = a;
    const std::string where = path.empty() ? std::string(name) : path + "." + std::string(name);
    throw Error(where,
                fmt::format("unknown key{}; allowed here: {}",
                            closest.empty() ? "" : fmt::format(" (did you mean '{}'?)", closest), join(allowed)));
  }
}

std::string child(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}
std::string element(const std::string& path, std::size_t i) { return fmt::format("{}[{}]", path, i); }

double finite(double v, const std::string& path) {
  if (!std::isfinite(v)) throw Error(path, fmt::format("value {} is not allowed, must be a finite number", v));
  return v;
}

double number(const toml::node& node, const std::string& path) {
  if (auto v = node.as_integer()) return static_cast<double>(v->get());
  if (auto v = node.as_floating_point()) return finite(v->get(), path);
  throw Error(path, fmt::format("is {}, must be a number", type_name(node)));
}

/// A probability: a number, or an exact fraction written as a string "p/q".
double probability(const toml::node& node, const std::string& path) {
  if (auto s = node.as_string()) {
    const std::string& text = s->get();
    std::istringstream in(text);
    double p = 0, q = 0;
    char slash = 0;
    if ((in >> p >> slash >> q) && slash == '/' && in.peek() == std::char_traits<char>::eof() && q > 0 &&
        std::isfinite(p) && std::isfinite(q))
      return p / q;
    throw Error(path, fmt::format("\"{}\" is not a probability; write a number or a fraction such as \"5/11\"", text));
  }
  return number(node, path);
}

std::int64_t integer(const toml::node& node, const std::string& path, std::int64_t lo, std::int64_t hi) {
  const auto* v = node.as_integer();
  if (!v) throw Error(path, fmt::format("is {}, must be an integer", type_name(node)));
  if (v->get() < lo || v->get() > hi)
    throw Error(path, fmt::format("value {} is out of range, must be in {}..{}", v->get(), lo, hi));
  return v->get();
}

// A number of energy units (dmin, dmax, bmax, cmax, initial_storage), none of which can be
// negative. A value within ±kMaxUnits goes on to the group's checks (model/population.cpp),
// whose messages say what it must be for its key (≥ 0, dmin ≤ dmax, cmax ≥ dmin, …); one beyond
// is refused here by the bound it breaks, never by a range with a negative end.
std::int32_t units(const toml::node& node, const std::string& path) {
  const auto* v = node.as_integer();
  if (!v) throw Error(path, fmt::format("is {}, must be an integer", type_name(node)));
  if (v->get() > kMaxUnits)
    throw Error(path, fmt::format("value {} is more than the limit of {} units; give the energies in a larger unit",
                                  v->get(), kMaxUnits));
  if (v->get() < -std::int64_t{kMaxUnits})
    throw Error(path, fmt::format("value {} is not allowed, must be ≥ 0", v->get()));
  return static_cast<std::int32_t>(v->get());
}

const toml::array& array(const toml::node& node, const std::string& path) {
  if (const auto* a = node.as_array()) return *a;
  throw Error(path, fmt::format("is {}, must be an array", type_name(node)));
}

const toml::table& table(const toml::node& node, const std::string& path) {
  if (const auto* t = node.as_table()) return *t;
  throw Error(path, fmt::format("is {}, must be a table", type_name(node)));
}

template <class Read>
std::vector<double> list(const toml::node& node, const std::string& path, Read read) {
  std::vector<double> out;
  const toml::array& a = array(node, path);
  for (std::size_t i = 0; i < a.size(); ++i) out.push_back(read(*a.get(i), element(path, i)));
  return out;
}

const toml::node& required(const toml::table& t, std::string_view key, const std::string& path, std::string_view what) {
  if (const toml::node* node = t.get(key)) return *node;
  throw Error(child(path, key), fmt::format("is missing; {}", what));
}

/// A list of values, or a range table {from, to, count} of evenly spaced values.
std::vector<double> values_or_range(const toml::node& node, const std::string& path) {
  if (const auto* t = node.as_table()) {
    check_keys(*t, path, {"from", "to", "count"});
    const double from = number(required(*t, "from", path, "a range needs from, to and count"), child(path, "from"));
    const double to = number(required(*t, "to", path, "a range needs from, to and count"), child(path, "to"));
    const auto count =
        integer(required(*t, "count", path, "a range needs from, to and count"), child(path, "count"), 1, 100000);
    if (count == 1 && from != to) throw Error(child(path, "count"), "is 1 but from ≠ to; use count ≥ 2 or from = to");
    std::vector<double> out;
    for (std::int64_t k = 0; k < count; ++k)
      out.push_back(count == 1 ? from : from + (to - from) * static_cast<double>(k) / static_cast<double>(count - 1));
    return out;
  }
  return list(node, path, number);
}

RenewableChain read_renewables(const toml::table& root) {
  const std::string path = "renewables";
  const toml::table& t =
      table(required(root, "renewables", "", "a scenario needs [renewables] with forecast, levels, transition"), path);
  check_keys(t, path, {"forecast", "levels", "transition", "initial"});
  std::vector<double> forecast =
      list(required(t, "forecast", path, "give ê^t for every stage"), child(path, "forecast"), number);
  std::vector<double> levels =
      list(required(t, "levels", path, "give the forecast-error levels Ω"), child(path, "levels"), number);
  std::vector<Matrix> transitions;
  if (const toml::node* q = t.get("transition")) {
    const std::string qpath = child(path, "transition");
    const toml::array& outer = array(*q, qpath);
    auto read_matrix = [&](const toml::array& rows, const std::string& mpath) {
      Matrix m;
      for (std::size_t r = 0; r < rows.size(); ++r) m.push_back(list(*rows.get(r), element(mpath, r), probability));
      return m;
    };
    // One matrix (rows of numbers) or one per transition (an array of matrices).
    const bool per_transition = !outer.empty() && outer.get(0)->is_array() && outer.get(0)->as_array()->size() > 0 &&
                                outer.get(0)->as_array()->get(0)->is_array();
    if (per_transition)
      for (std::size_t k = 0; k < outer.size(); ++k)
        transitions.push_back(read_matrix(array(*outer.get(k), element(qpath, k)), element(qpath, k)));
    else
      transitions.push_back(read_matrix(outer, qpath));
  }
  std::vector<double> initial;
  if (const toml::node* p = t.get("initial")) initial = list(*p, child(path, "initial"), probability);
  return RenewableChain(std::move(forecast), std::move(levels), std::move(transitions), std::move(initial));
}

// A number, or a list of numbers (one per stage) when `per_stage`.
void number_or_stage_list(const toml::node& node, const std::string& path, double& shared,
                          std::vector<double>& per_stage) {
  if (node.is_array())
    per_stage = list(node, path, number);
  else
    shared = number(node, path);
}

std::vector<std::vector<double>> read_table(const toml::node& node, const std::string& path) {
  const toml::array& rows = array(node, path);
  std::vector<std::vector<double>> out;
  for (std::size_t t = 0; t < rows.size(); ++t) {
    const std::string row = element(path, t);
    if (!rows.get(t)->is_array())
      throw Error(row, fmt::format("is {}, must be an array (one row per stage, one value per renewable level)",
                                   type_name(*rows.get(t))));
    out.push_back(list(*rows.get(t), row, number));
  }
  return out;
}

std::vector<TariffBlock> read_blocks(const toml::node& node, const std::string& path) {
  const toml::array& a = array(node, path);
  std::vector<TariffBlock> out;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const std::string key = element(path, k);
    const toml::array& b = array(*a.get(k), key);
    if (b.size() != 3)
      throw Error(key, fmt::format("has {} values, must be [first_stage, last_stage, price]", b.size()));
    TariffBlock block;
    block.first_stage = static_cast<int>(integer(*b.get(0), element(key, 0), 1, 1'000'000));
    block.last_stage = static_cast<int>(integer(*b.get(1), element(key, 1), 1, 1'000'000));
    block.price = number(*b.get(2), element(key, 2));
    out.push_back(block);
  }
  return out;
}

PricingRule read_pricing(const toml::table& root, std::optional<PricingGrid>& grid) {
  const std::string path = "pricing";
  const toml::table& t =
      table(required(root, "pricing", "", "a scenario needs [pricing] with alpha, beta, gamma1, gamma2"), path);
  PricingRule p;
  if (const toml::node* r = t.get("rule")) {
    if (!r->is_string()) throw Error(child(path, "rule"), fmt::format("is {}, must be a string", type_name(*r)));
    try {
      p.family = kPriceRuleFamilies.parse(r->as_string()->get(), child(path, "rule"));
    } catch (const SettingsError&) {
      throw Error(child(path, "rule"),
                  fmt::format("\"{}\" is not known, must be {}", r->as_string()->get(), kPriceRuleFamilies.choices()));
    }
  }
  switch (p.family) {
    case PriceRuleFamily::Study:
      check_keys(t, path, {"rule", "alpha", "beta", "gamma1", "gamma2", "grid"});
      p.alpha = number(required(t, "alpha", path, "the pricing rule needs α > 0"), child(path, "alpha"));
      p.beta = number(required(t, "beta", path, "the pricing rule needs β > 0"), child(path, "beta"));
      p.gamma1 = number(required(t, "gamma1", path, "the pricing rule needs γ1 > 0"), child(path, "gamma1"));
      p.gamma2 = number(required(t, "gamma2", path, "the pricing rule needs γ2 > 0"), child(path, "gamma2"));
      break;
    case PriceRuleFamily::TwoTier: {
      check_keys(t, path, {"rule", "alpha", "beta", "gamma1", "gamma2", "threshold", "alpha_high", "grid"});
      const char* what = "rule = \"two-tier\" needs alpha, beta, gamma1, gamma2 > 0, threshold ≥ 0, alpha_high > 0";
      p.alpha = number(required(t, "alpha", path, what), child(path, "alpha"));
      p.beta = number(required(t, "beta", path, what), child(path, "beta"));
      p.gamma1 = number(required(t, "gamma1", path, what), child(path, "gamma1"));
      p.gamma2 = number(required(t, "gamma2", path, what), child(path, "gamma2"));
      p.threshold = number(required(t, "threshold", path, what), child(path, "threshold"));
      p.alpha_high = number(required(t, "alpha_high", path, what), child(path, "alpha_high"));
      break;
    }
    case PriceRuleFamily::PerStage: {
      check_keys(t, path, {"rule", "alpha", "beta", "gamma1", "gamma2", "grid"});
      const char* what = "rule = \"per-stage\" needs a list with one value per stage";
      p.stage_alpha = list(required(t, "alpha", path, what), child(path, "alpha"), number);
      p.stage_beta = list(required(t, "beta", path, what), child(path, "beta"), number);
      const char* gamma = "rule = \"per-stage\" needs γ > 0, one number or one per stage";
      number_or_stage_list(required(t, "gamma1", path, gamma), child(path, "gamma1"), p.gamma1, p.stage_gamma1);
      number_or_stage_list(required(t, "gamma2", path, gamma), child(path, "gamma2"), p.gamma2, p.stage_gamma2);
      break;
    }
    case PriceRuleFamily::TimeOfUse:
      check_keys(t, path, {"rule", "blocks", "grid"});
      p.blocks = read_blocks(
          required(t, "blocks", path, "rule = \"time-of-use\" needs blocks = [[first_stage, last_stage, price], ...]"),
          child(path, "blocks"));
      break;
    case PriceRuleFamily::AffineTable: {
      check_keys(t, path, {"rule", "a", "b", "grid"});
      const char* what = "rule = \"affine-table\" needs tables a and b, one row per stage, one value per level";
      p.table_a = read_table(required(t, "a", path, what), child(path, "a"));
      p.table_b = read_table(required(t, "b", path, what), child(path, "b"));
      break;
    }
  }
  if (const toml::node* g = t.get("grid")) {
    const std::string gpath = child(path, "grid");
    const toml::table& gt = table(*g, gpath);
    check_keys(gt, gpath, {"alpha", "beta"});
    grid = PricingGrid{
        values_or_range(required(gt, "alpha", gpath, "the grid needs the α values (a list or {from, to, count})"),
                        child(gpath, "alpha")),
        values_or_range(required(gt, "beta", gpath, "the grid needs the β values (a list or {from, to, count})"),
                        child(gpath, "beta"))};
  }
  return p;
}

std::optional<LeaderCosts> read_leader(const toml::table& root) {
  const toml::node* node = root.get("leader");
  if (!node) return std::nullopt;
  const std::string path = "leader";
  const toml::table& t = table(*node, path);
  check_keys(t, path, {"unit_cost", "penalty", "target"});
  LeaderCosts c;
  c.unit_cost = number(required(t, "unit_cost", path, "give C > 0, the unit cost of controllable generation"),
                       child(path, "unit_cost"));
  c.penalty = number(required(t, "penalty", path, "give k > 0, the penalty weight"), child(path, "penalty"));
  c.target =
      number(required(t, "target", path, "give r0, the target of controllable generation"), child(path, "target"));
  return c;
}

UserGroup read_group(const toml::table& t, const std::string& path) {
  check_keys(t, path,
             {"count", "counts", "theta", "utility", "dmin", "dmax", "bmax", "cmax", "initial_storage",
              "charge_efficiency", "discharge_efficiency", "standing_loss", "charge_limit", "discharge_limit",
              "throughput_cost", "holding_cost", "generation_share", "generation"});
  UserGroup g;
  g.key = path;
  if (const toml::node* h = t.get("utility")) {
    g.utility = list(*h, child(path, "utility"), number);
    if (g.utility.empty()) throw Error(child(path, "utility"), "is empty, must list H(0), H(1), ..., H(cmax)");
  }
  const toml::node* theta_node = t.get("theta");
  if (!theta_node && g.utility.empty())
    required(
        t, "theta", path,
        "every user needs θ > 0: a number, a list, or {distribution = ...}; or a table utility = [H(0), ..., H(cmax)]");
  const std::string tpath = child(path, "theta");
  if (!theta_node) {
    // a utility table instead of θ
  } else if (const toml::node& theta = *theta_node; const auto* dist = theta.as_table()) {
    ThetaDistribution d;
    const std::string kind = [&] {
      const toml::node& k = required(*dist, "distribution", tpath, "name the distribution: \"uniform\" or \"normal\"");
      if (!k.is_string())
        throw Error(child(tpath, "distribution"),
                    fmt::format("is {}, must be \"uniform\" or \"normal\"", type_name(k)));
      return k.as_string()->get();
    }();
    if (kind == "uniform") {
      check_keys(*dist, tpath, {"distribution", "low", "high", "seed", "classes"});
      d.kind = ThetaDistribution::Kind::Uniform;
      d.first = number(required(*dist, "low", tpath, "a uniform θ needs low and high"), child(tpath, "low"));
      d.second = number(required(*dist, "high", tpath, "a uniform θ needs low and high"), child(tpath, "high"));
    } else if (kind == "normal") {
      check_keys(*dist, tpath, {"distribution", "mean", "sd", "seed", "classes"});
      d.kind = ThetaDistribution::Kind::Normal;
      d.first = number(required(*dist, "mean", tpath, "a normal θ needs mean and sd"), child(tpath, "mean"));
      d.second = number(required(*dist, "sd", tpath, "a normal θ needs mean and sd"), child(tpath, "sd"));
    } else {
      throw Error(child(tpath, "distribution"),
                  fmt::format("\"{}\" is not known, must be \"uniform\" or \"normal\"", kind));
    }
    // Drawn per user with a seed, or discretised into K classes.
    const toml::node* seed = dist->get("seed");
    const toml::node* classes = dist->get("classes");
    if (seed && classes)
      throw Error(child(tpath, "classes"),
                  "is given together with seed; give seed (θ drawn per user) or classes (θ discretised into that many "
                  "classes of equal probability), not both");
    if (classes)
      d.classes = integer(*classes, child(tpath, "classes"), 1, std::numeric_limits<std::int64_t>::max());
    else
      d.seed = static_cast<std::uint64_t>(integer(
          required(*dist, "seed", tpath,
                   "a drawn θ needs a seed, for reproducible results (or classes = K to discretise the distribution)"),
          child(tpath, "seed"), 0, std::numeric_limits<std::int64_t>::max()));
    g.theta_distribution = d;
  } else if (theta_node->is_array()) {
    g.theta = list(*theta_node, tpath, number);
  } else {
    g.theta = {number(*theta_node, tpath)};
  }
  if (const toml::node* c = t.get("counts")) {
    const std::string cpath = child(path, "counts");
    const toml::array& a = array(*c, cpath);
    if (a.empty()) throw Error(cpath, "is empty; give the number of users at each θ value");
    for (std::size_t k = 0; k < a.size(); ++k)
      g.counts.push_back(integer(*a.get(k), element(cpath, k), 0, std::numeric_limits<std::int64_t>::max()));
  }
  if (const toml::node* c = t.get("count")) {
    g.count = integer(*c, child(path, "count"), 1, std::numeric_limits<std::int64_t>::max());
  } else if (!g.counts.empty()) {
    g.count = 0;  // Σ counts (validate() names a zero count or an overflow)
    for (const std::int64_t k : g.counts)
      if (k > 0 && g.count <= std::numeric_limits<std::int64_t>::max() - k) g.count += k;
    g.count = std::max<std::int64_t>(g.count, 1);
  } else if (g.theta.size() > 1) {
    g.count = static_cast<std::int64_t>(g.theta.size());
  }
  g.dmin = t.get("dmin") ? units(*t.get("dmin"), child(path, "dmin")) : 0;
  g.dmax = units(required(t, "dmax", path, "give the largest demand dmax"), child(path, "dmax"));
  if (const toml::node* b = t.get("bmax")) g.bmax = units(*b, child(path, "bmax"));
  if (const toml::node* c = t.get("cmax")) g.cmax = units(*c, child(path, "cmax"));
  if (const toml::node* b = t.get("initial_storage")) g.initial_storage = units(*b, child(path, "initial_storage"));
  StoragePhysics& physics = g.physics;
  for (const auto& [name, value] :
       {std::pair{"charge_efficiency", &physics.charge_efficiency},
        std::pair{"discharge_efficiency", &physics.discharge_efficiency},
        std::pair{"standing_loss", &physics.standing_loss}, std::pair{"charge_limit", &physics.charge_limit},
        std::pair{"discharge_limit", &physics.discharge_limit}, std::pair{"throughput_cost", &physics.throughput_cost},
        std::pair{"holding_cost", &physics.holding_cost}})
    if (const toml::node* v = t.get(name)) *value = number(*v, child(path, name));
  if (const toml::node* v = t.get("generation_share"))
    physics.generation_share = number(*v, child(path, "generation_share"));
  if (const toml::node* v = t.get("generation")) {
    physics.generation = list(*v, child(path, "generation"), number);
    if (physics.generation.empty())
      throw Error(child(path, "generation"), "is empty, must list own generation g¹, ..., g^T (one value per stage)");
  }
  return g;
}

std::vector<UserGroup> read_users(const toml::table& root) {
  const toml::node& node = required(root, "users", "", "a scenario needs at least one [[users]] group");
  const toml::array& groups = array(node, "users");
  if (groups.empty()) throw Error("users", "is empty; a scenario needs at least one [[users]] group (n ≥ 1)");
  std::vector<UserGroup> out;
  for (std::size_t k = 0; k < groups.size(); ++k) {
    const std::string path = element("users", k);
    out.push_back(read_group(table(*groups.get(k), path), path));
    out.back().line = groups.get(k)->source().begin.line;
    out.back().validate();
  }
  return out;
}

/// Refuses control characters (a NUL, a line end, an escape) in a name that reaches tables,
/// figures and the report's HTML.
void require_printable(const std::string& text, const std::string& path) {
  for (std::size_t i = 0; i < text.size(); ++i)
    if (const auto c = static_cast<unsigned char>(text[i]); c < 0x20 || c == 0x7f)
      throw Error(path, fmt::format("holds the control character U+{:04X} at position {}; a name or unit must be "
                                    "printable text (e.g. \"kWh\")",
                                    c, i + 1));
}

std::string string_value(const toml::node& node, const std::string& path) {
  if (!node.is_string()) throw Error(path, fmt::format("is {}, must be a string", type_name(node)));
  const std::string& text = node.as_string()->get();
  require_printable(text, path);
  return text;
}

Units read_units(const toml::table& root) {
  Units u;
  const toml::node* node = root.get("units");
  if (!node) return u;
  const toml::table& t = table(*node, "units");
  check_keys(t, "units", {"energy", "money", "stage_length"});
  for (auto [key, field] :
       {std::pair{"energy", &u.energy}, std::pair{"money", &u.money}, std::pair{"stage_length", &u.stage_length}})
    if (const toml::node* v = t.get(key)) {
      *field = string_value(*v, child("units", key));
      if (field->empty() || field->find_first_not_of(" \t") == std::string::npos)
        throw Error(child("units", key), "is empty; name the unit (e.g. energy = \"kWh\") or leave the key out");
    }
  return u;
}

std::optional<double> read_baseline(const toml::table& root) {
  const toml::node* node = root.get("baseline");
  if (!node) return std::nullopt;
  const toml::table& t = table(*node, "baseline");
  check_keys(t, "baseline", {"flat_price"});
  const double p = number(required(t, "flat_price", "baseline", "give the flat price of the baseline tariff (> 0)"),
                          "baseline.flat_price");
  if (!(p > 0)) throw Error("baseline.flat_price", fmt::format("value {} is not allowed, must be > 0", p));
  return p;
}

SolverSettings read_solver(const toml::table& root) {
  SolverSettings s;
  const toml::node* node = root.get("solver");
  if (!node) return s;
  const toml::table& t = table(*node, "solver");
  check_keys(t, "solver", {"method", "seed", "tolerance", "max_iterations"});
  if (const toml::node* m = t.get("method")) {
    if (!m->is_string())
      throw Error("solver.method", fmt::format("is {}, must be \"potential\" or \"fip\"", type_name(*m)));
    s.method = m->as_string()->get();
  }
  if (const toml::node* v = t.get("seed"))
    s.seed = static_cast<std::uint64_t>(integer(*v, "solver.seed", 0, std::numeric_limits<std::int64_t>::max()));
  if (const toml::node* v = t.get("tolerance")) s.tolerance = number(*v, "solver.tolerance");
  if (const toml::node* v = t.get("max_iterations"))
    s.max_iterations = integer(*v, "solver.max_iterations", 1, std::numeric_limits<std::int64_t>::max());
  return s;
}

/// The scenario of the document `root`. `parsed`: the memory the document and its text take
/// (memory_to_parse), alive while the scenario is built and so counted in its estimate.
Scenario build(const toml::table& root, long double parsed) {
  check_keys(root, "",
             {"name", "description", "renewables", "pricing", "leader", "users", "solver", "units", "baseline"});
  Scenario s;
  if (const toml::node* name = root.get("name")) {
    if (!name->is_string()) throw Error("name", fmt::format("is {}, must be a string", type_name(*name)));
    s.name = name->as_string()->get();
    require_printable(s.name, "name");
  }
  if (const toml::node* d = root.get("description"); d && !d->is_string())
    throw Error("description", fmt::format("is {}, must be a string", type_name(*d)));
  s.chain = read_renewables(root);
  s.pricing = read_pricing(root, s.grid);
  s.leader = read_leader(root);
  s.solver = read_solver(root);
  s.units = read_units(root);
  s.baseline_flat_price = read_baseline(root);
  const std::vector<UserGroup> groups = read_users(root);
  for (const UserGroup& g : groups) {
    g.physics.validate_stages(g.key, s.chain.stages());
    g.physics.validate_generation(g.key, s.chain);
  }

  // Estimate before allocating: the population, one profile over every stage game, values,
  // and the parsed file (its text and toml++'s document), still in memory while they are made.
  const auto n = static_cast<std::uint64_t>(count_users(groups));
  const auto stage_games = static_cast<std::uint64_t>(s.chain.stage_games());
  std::int32_t largest_dmax = 0;
  for (const UserGroup& g : groups) largest_dmax = std::max(largest_dmax, g.dmax);
  const long double need = static_cast<long double>(n) * (Population::bytes_per_user + kBytesPerUserExtra +
                                                          DemandProfile::bytes_per_demand(largest_dmax) * stage_games);
  const long double per_stage_games = static_cast<long double>(stage_games) * kBytesPerStageGame + parsed;
  const std::string what = fmt::format("{} users over {} stage games", n, stage_games);
  const std::string with_parse = fmt::format(
      ", with the parsed scenario file (about {:.3g} GB: its text and document),", static_cast<double>(parsed / 1e9));
  // The horizon is to blame when the stage games alone do not fit.
  if (per_stage_games > static_cast<long double>(memory_budget().bytes))
    require_memory(per_stage_games + need,
                   what + fmt::format(" ({} stages × {} levels)", s.chain.stages(), s.chain.levels()) + with_parse,
                   "renewables.forecast", "use fewer stages (renewables.forecast) or forecast-error levels");
  require_memory(per_stage_games + need, what + with_parse, "users", "reduce the group counts");
  s.users = Population::from_groups(groups);
  s.validate();
  return s;
}

/// The line of the node at `key`, or of its nearest enclosing node; 0 if none.
std::size_t line_of(const toml::table& root, std::string key) {
  while (!key.empty()) {
    if (toml::node_view<const toml::node> view = toml::at_path(root, key); view)
      return view.node()->source().begin.line;
    const std::size_t cut = key.find_last_of(".[");
    if (cut == std::string::npos) break;
    key.resize(cut);
  }
  return 0;
}

}  // namespace

Scenario parse_scenario(std::string_view text, const std::string& source) {
  if (text.size() > kMaxScenarioBytes)
    throw Error(
        fmt::format("{}: is larger than the limit of {} MB for a scenario file", source, kMaxScenarioBytes >> 20));
  check_line_lengths(text, source, "scenario file", kMaxScenarioLine);
  require_memory_to_parse(source, text.size(), kScenarioParseCost);
  check_toml_structure(text, source);
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw Error(fmt::format("{}:{}:{}: not valid TOML: {}", source, e.source().begin.line, e.source().begin.column,
                            e.description()));
  }
  try {
    Scenario s = build(root, memory_to_parse(text.size(), kScenarioParseCost));
    s.source = source;
    s.source_sha256 = sha256_hex(text);
    return s;
  } catch (const Error& e) {
    if (e.key().empty()) throw Error(fmt::format("{}: {}", source, e.what()));
    const std::size_t line = line_of(root, e.key());
    throw Error(line ? fmt::format("{}:{}: {}: {}", source, line, e.key(), e.detail())
                     : fmt::format("{}: {}: {}", source, e.key(), e.detail()));
  }
}

Scenario load_scenario(const std::filesystem::path& file) {
  require_memory_to_parse(file, kScenarioParseCost);  // before reading it
  return parse_scenario(read_text_file(file, "scenario file", kMaxScenarioBytes), file.string());
}

}  // namespace smg
