#include "smg/results/report_html.hpp"

#include <algorithm>
#include <cctype>
#include <iterator>
#include <ostream>
#include <sstream>

#include <fmt/format.h>

#include "smg/util/error.hpp"

namespace smg {
namespace {

// Numbers as a reader wants them: six significant digits, and "-" for an absent value.
std::string num(double v) { return fmt::format("{:.6g}", v); }
std::string num(const std::optional<double>& v) { return v ? num(*v) : std::string("–"); }
/// A value and, if it is an estimate, its standard error.
std::string num(const std::optional<double>& v, const std::optional<double>& standard_error) {
  return standard_error && v ? num(v) + " ± " + num(*standard_error) : num(v);
}

/// A NashConv bound by information relaxation per user / summed over users, named by its class:
/// a certificate when every path was enumerated, statistical (mean ± SE, mean + 2·SE) when sampled.
std::string bound_text(const RelaxationBound& b) {
  const ReportedNashConv v = reported_nashconv(b.sum_over_users, b.mean_per_user);
  if (b.exact)
    return "≤ " + num(v.mean_per_user) + " / " + num(v.sum_over_users) + " (" + b.method_name() + "; a certificate)";
  return fmt::format("≤ {} ± {} / {} ({}; mean + 2·SE = {}, a statistical certificate at about {:.1f} %)",
                     num(v.mean_per_user), num(b.standard_error), num(v.sum_over_users), b.method_name(),
                     num(v.mean_per_user + 2 * b.standard_error), 100 * kRelaxationConfidenceLevel);
}

std::string list(const std::vector<double>& values) {
  std::string out;
  for (std::size_t k = 0; k < values.size(); ++k) out += (k ? ", " : "") + fmt::format("{:g}", values[k]);
  return out;
}

/// The page's writer: HTML text to a stream, and the sections' titles for the table of contents.
/// Without a stream it writes nothing and only notes the sections (the first of the page's two
/// passes: the contents precede the sections they list).
class Html {
 public:
  explicit Html(std::ostream* out) : out_(out) {}
  void raw(std::string_view s) {
    if (out_) *out_ << s;
  }
  void text(std::string_view s) {
    if (out_) *out_ << html_escape(s);
  }
  void element(std::string_view tag, std::string_view content) {
    if (out_) *out_ << fmt::format("<{0}>{1}</{0}>\n", tag, html_escape(content));
  }
  void row(std::string_view key, std::string_view value) {
    if (out_) *out_ << fmt::format("<tr><th>{}</th><td>{}</td></tr>\n", html_escape(key), html_escape(value));
  }
  void header_row(const std::vector<std::string>& cells) { cells_row("th", cells); }
  void data_row(const std::vector<std::string>& cells) { cells_row("td", cells); }
  /// A section's heading, with an anchor the table of contents links to. `title` is this file's
  /// own HTML text (a literal), not escaped.
  void section(std::string_view title) {
    std::string id = "s" + std::to_string(sections_.size() + 1);
    if (out_) *out_ << fmt::format("<a id=\"{}\"></a><h2>{}</h2>\n", id, title);
    sections_.emplace_back(std::move(id), title);
  }
  /// The sections so far, as a list of links.
  std::string contents() const {
    std::string nav = "<nav class=\"contents\"><b>Contents</b><ol>\n";
    for (const auto& [id, title] : sections_) nav += fmt::format("<li><a href=\"#{}\">{}</a></li>\n", id, title);
    return nav + "</ol></nav>\n";
  }

 private:
  void cells_row(std::string_view tag, const std::vector<std::string>& cells) {
    if (!out_) return;
    *out_ << "<tr>";
    for (const std::string& c : cells) *out_ << '<' << tag << '>' << html_escape(c) << "</" << tag << '>';
    *out_ << "</tr>\n";
  }
  std::ostream* out_;
  std::vector<std::pair<std::string, std::string>> sections_;  // anchor, title
};

constexpr std::string_view kStyle = R"(
body { font-family: "DejaVu Sans", Arial, sans-serif; color: #222; background: #fff; margin: 0 auto;
       max-width: 1100px; padding: 1.2em 1.6em 3em; line-height: 1.45; }
h1 { font-size: 1.6em; margin-bottom: 0.1em; }
h2 { font-size: 1.25em; border-bottom: 1px solid #bbb; padding-bottom: 0.2em; margin-top: 1.8em; }
p.meta { color: #555; margin-top: 0; }
nav.contents { font-size: 0.92em; background: #f6f6f6; border: 1px solid #ddd; padding: 0.4em 1em; margin: 1em 0;
               display: inline-block; }
nav.contents ol { margin: 0.3em 0 0.2em; padding-left: 1.6em; columns: 2; column-gap: 2.5em; }
table { border-collapse: collapse; margin: 0.6em 0 1em; font-size: 0.92em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.7em; text-align: left; vertical-align: top; }
table.numbers td { text-align: right; font-variant-numeric: tabular-nums; }
span.change { color: #555; font-size: 0.85em; white-space: nowrap; }
tr th { background: #f2f2f2; font-weight: 600; }
figure { margin: 1.4em 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { color: #444; font-size: 0.92em; max-width: 860px; }
ul.notes li { margin-bottom: 0.3em; }
div.warning { border-left: 5px solid #c0392b; background: #fdf2f0; padding: 0.5em 1em; margin: 1em 0; }
div.warning p { margin: 0.3em 0; }
code { background: #f4f4f4; padding: 0 0.25em; }
)";

/// "(kWh)" after a quantity's name.
std::string in(const std::string& unit) { return " (" + unit + ")"; }

void scenario_section(Html& h, const ReportPage& page) {
  const Scenario& s = *page.scenario;
  const RenewableChain& chain = s.chain;
  const UnitNames u(s.units);
  h.section("Scenario");
  h.raw("<table>\n");
  h.row("file", page.scenario_file);
  if (!s.source_sha256.empty()) h.row("SHA-256 of the file", s.source_sha256);
  h.row("units", fmt::format("energy: {}; money: {}; price: {}; stage length: {}", u.energy, u.money, u.price,
                             u.stage.empty() ? "not given" : u.stage));
  h.row("users n", fmt::format("{}", s.users_count()));
  if (!s.users.utility_tables.empty()) {
    std::string tables;
    for (const auto& table : s.users.utility_tables) tables += (tables.empty() ? "[" : "; [") + list(table) + "]";
    h.row("utility H(0..cmax) tables", tables);
  }
  if (!s.users.theta.empty()) {
    const auto [lo, hi] = std::minmax_element(s.users.theta.begin(), s.users.theta.end());
    const auto [dlo, dhi] = std::minmax_element(s.users.dmin.begin(), s.users.dmin.end());
    const auto [ulo, uhi] = std::minmax_element(s.users.dmax.begin(), s.users.dmax.end());
    if (s.users.utility_tables.empty())
      h.row("θ (marginal utility" + in(u.price) + ")", fmt::format("from {:g} to {:g}", *lo, *hi));
    h.row("demand sets D_i" + in(u.energy), *dlo == *dhi && *ulo == *uhi
                                                ? fmt::format("{{{}, …, {}}} for every user", *dlo, *ulo)
                                                : fmt::format("dmin {}..{}, dmax {}..{}", *dlo, *dhi, *ulo, *uhi));
  }
  if (std::any_of(s.users.bmax.begin(), s.users.bmax.end(), [](std::int32_t b) { return b > 0; })) {
    const auto [blo, bhi] = std::minmax_element(s.users.bmax.begin(), s.users.bmax.end());
    const auto [clo, chi] = std::minmax_element(s.users.cmax.begin(), s.users.cmax.end());
    h.row("storage" + in(u.energy),
          fmt::format("capacity bmax {}, consumption cmax {}",
                      *blo == *bhi ? fmt::format("{}", *blo) : fmt::format("{}..{}", *blo, *bhi),
                      *clo == *chi ? fmt::format("{}", *clo) : fmt::format("{}..{}", *clo, *chi)));
  }
  std::vector<double> forecast;
  for (int t = 0; t < chain.stages(); ++t) forecast.push_back(chain.forecast(t));
  h.row("stages T",
        u.stage.empty() ? fmt::format("{}", chain.stages()) : fmt::format("{} (each {})", chain.stages(), u.stage));
  h.row("renewable forecast ê^t" + in(u.energy), list(forecast));
  h.row("forecast-error levels Ω" + in(u.energy), list(chain.level_values()));
  h.row("initial distribution p¹", list(chain.initial()));
  if (chain.shared_transition()) {
    std::string rows;
    for (const auto& r : chain.transitions().front()) rows += (rows.empty() ? "[" : "; [") + list(r) + "]";
    h.row("transition q̂(ω' | ω), every step", rows);
  } else {
    h.row("transition q̂(ω' | ω)", fmt::format("one matrix per step ({} steps)", chain.transitions().size()));
  }
  const PricingRule& p = s.pricing;
  h.row("pricing rule",
        p.family == PriceRuleFamily::Study
            ? fmt::format("P(d, e) = α/(n·e + γ1)·d + β/(e + γ2) with α = {:g}, β = {:g}, γ1 = {:g}, γ2 = {:g}",
                          p.alpha, p.beta, p.gamma1, p.gamma2)
            : p.summary());
  if (s.leader)
    h.row("leader costs", fmt::format("unit cost C = {:g} ({}), penalty k = {:g}, target r0 = {:g} ({})",
                                      s.leader->unit_cost, u.price, s.leader->penalty, s.leader->target, u.energy));
  if (s.grid) h.row("pricing grid", fmt::format("α ∈ {{{}}}, β ∈ {{{}}}", list(s.grid->alpha), list(s.grid->beta)));
  if (s.baseline_flat_price)
    h.row("baseline flat price" + in(u.price), fmt::format("{:g} ([baseline] flat_price)", *s.baseline_flat_price));
  h.raw("</table>\n");
}

// One column per solve: the equilibrium at the scenario's prices, FIP's, and the one at the
// leader's best prices, so that the numbers compare across a row.
void numbers_section(Html& h, const ReportPage& page) {
  const DemandGameSolution& eq = *page.equilibrium;
  const DemandGameSolution* fip = page.fip;
  const PricingSearchResult* pricing = page.pricing;
  const DemandGameSolution* best = pricing && pricing->best_solution ? &*pricing->best_solution : nullptr;
  auto prices = [](double alpha, double beta) { return fmt::format("α = {:g}, β = {:g}", alpha, beta); };
  const UnitNames u(page.scenario->units);
  std::vector<std::string> head{"", "equilibrium at the scenario's prices"};
  std::vector<std::vector<std::string>> rows{{"prices"},
                                             {"solver"},
                                             {"NE gap, the max over stage games" + in(u.money)},
                                             {"leader payoff U" + in(u.money)},
                                             {"expected potential Σ Pr·φ" + in(u.money)},
                                             {"FIP iterations"}};
  auto column = [&](const DemandGameSolution& s, const std::string& iterations) {
    rows[0].push_back(prices(s.pricing.alpha, s.pricing.beta));
    rows[1].push_back(s.solver);
    rows[2].push_back(num(s.ne_gap));
    rows[3].push_back(num(s.leader_payoff));
    rows[4].push_back(num(s.expected_potential));
    rows[5].push_back(iterations);
  };
  column(eq, "–");
  if (fip) {
    head.push_back("FIP at the scenario's prices");
    column(*fip, fip->fip
                     ? fmt::format("{} ({})", fip->fip->iterations, fip->fip->converged ? "converged" : "NOT converged")
                     : std::string("–"));
  }
  if (pricing) {
    head.push_back("equilibrium at the leader's best prices");
    if (best) {
      column(*best, "–");
    } else {
      const PricingGridPoint& p = pricing->best();
      for (auto& r : rows) r.push_back("–");
      rows[0].back() = prices(p.alpha, p.beta);
      rows[3].back() = num(p.leader_payoff);
    }
  }
  h.section("Key numbers");
  h.raw("<table class=\"numbers\">\n");
  h.header_row(head);
  for (const auto& r : rows) {
    h.raw("<tr><th>" + html_escape(r[0]) + "</th>");
    for (std::size_t k = 1; k < r.size(); ++k) h.raw("<td>" + html_escape(r[k]) + "</td>");
    h.raw("</tr>\n");
  }
  h.raw("</table>\n<ul class=\"notes\">\n");
  h.element("li", "Equilibrium selection: " + eq.selection + ".");
  if (fip) h.element("li", "FIP: " + fip->selection + ".");
  if (pricing)
    h.element("li", fmt::format(
                        "Leader's best prices: the highest U over the {} points of the (α, β) grid (lower level: {}).",
                        pricing->grid.size(), pricing->solver));
  h.raw("</ul>\n");
}

// The pricing grid against the storage game G1: one column for the scenario's users and one for
// the same users without batteries, and what the batteries are worth to the leader.
void storage_pricing_section(Html& h, const ReportPage& page) {
  const UnitNames u(page.scenario->units);
  std::vector<const app::PriceResult*> columns{page.storage_pricing};
  std::vector<std::string> head{"", "the scenario's users"};
  if (page.storage_pricing_without) {
    columns.push_back(page.storage_pricing_without);
    head.back() = "with their batteries";
    head.push_back("without batteries");
  }
  h.section("The leader's prices against the storage game");
  h.raw("<table class=\"numbers\">\n");
  h.header_row(head);
  auto row = [&](const std::string& name, auto value) {
    h.raw("<tr><th>" + html_escape(name) + "</th>");
    for (const app::PriceResult* p : columns) h.raw("<td>" + html_escape(value(*p->storage, *p)) + "</td>");
    h.raw("</tr>\n");
  };
  using R = StoragePricingResult;
  using P = app::PriceResult;
  row("grid points", [](const R& r, const P& p) {
    return fmt::format("{} ({} α × {} β)", r.grid.size(), p.grid.alpha.size(), p.grid.beta.size());
  });
  row("points at NashConv ≤ the tolerance", [](const R& r, const P&) {
    return fmt::format("{} of {} (≤ {:g} per user)", r.grid.size() - r.unconverged(), r.grid.size(),
                       r.options.learning.nashconv_tolerance.value_or(0));
  });
  row("FP iterations, all points (most at one)", [](const R& r, const P&) {
    std::int64_t most = 0;
    for (const StoragePricingPoint& g : r.grid) most = std::max(most, g.iterations);
    return fmt::format("{} ({})", r.iterations, most);
  });
  row("best prices", [](const R& r, const P&) {
    return fmt::format("α = {:g}, β = {:g}", r.best_point().alpha, r.best_point().beta);
  });
  row("leader payoff U at the best prices" + in(u.money),
      [](const R& r, const P&) { return num(r.best_point().leader_payoff, r.best_point().leader_standard_error); });
  row("on the grid's edge", [](const R&, const P& p) { return p.edge.any() ? p.edge.describe() : std::string("no"); });
  row("NashConv at the best prices, per user / summed over users" + in(u.money), [](const R& r, const P&) {
    const ReportedNashConv nc = reported_nashconv(r.best_point().nashconv_sum, r.best_point().nashconv_mean);
    return num(nc.mean_per_user) + " / " + num(nc.sum_over_users) + " (" + r.best_point().nashconv_method + ")";
  });
  row("history-tree NashConv at the best prices, per user" + in(u.money), [](const R& r, const P&) {
    if (r.best.tree_certificate) return num(reported_nashconv(*r.best.tree_certificate).mean_per_user);
    return std::string(r.best_point().certificate ? "– (the NashConv above is exact)"
                                                  : "– (the path tree is above the node limit)");
  });
  row("NashConv bound by information relaxation at the best prices, per user / summed over users" + in(u.money),
      [](const R& r, const P& p) {
        if (p.bound) return bound_text(*p.bound);
        return std::string(r.best.tree_certificate || r.best_point().certificate
                               ? "– (not computed: the NashConv above is a certificate)"
                               : "– (not computed: smg price --bound none)");
      });
  h.raw("</table>\n<ul class=\"notes\">\n");
  h.element("li", fmt::format("At every grid point the users' equilibrium is learned by FP + MDP ({} variant, {} "
                              "starts, at most {} iterations), and U is the leader's expected payoff under it ({}).",
                              to_string(page.storage_pricing->storage->options.learning.variant),
                              page.storage_pricing->storage->options.warm_start ? "warm" : "cold",
                              page.storage_pricing->storage->options.learning.iterations,
                              page.storage_pricing->storage->best_point().exact ? "exact" : "Monte Carlo"));
  h.element("li",
            "NashConv by the Markov MDP bounds what a user gains by a Markov deviation; the history-tree "
            "NashConv, where the tree fits, bounds every deviation (docs/pricing.md); the bound by information "
            "relaxation, where the tree does not fit, bounds every deviation too, at any size (docs/model.md 4.8).");
  if (const app::PriceResult* w = page.storage_pricing_without) {
    const double with = page.storage_pricing->best_payoff(), without = w->best_payoff();
    h.element("li", fmt::format("The batteries are worth {} to the leader at each population's best prices: U = {} "
                                "with them against {} without{}. Without batteries the users are the same (θ, "
                                "utilities, D, cmax, own generation) with bmax = 0 (smg price --without-storage).",
                                num(with - without) + in(u.money), num(with), num(without),
                                without != 0 ? fmt::format(" ({:+.3g} %)", 100 * (with - without) / std::abs(without))
                                             : std::string()));
  }
  h.raw("</ul>\n");
}

// The indicators of every tariff, one column each (leader/indicators.hpp).
void demand_response_section(Html& h, const ReportPage& page) {
  const std::vector<app::TariffIndicators>& tariffs = *page.indicators;
  const UnitNames u(page.scenario->units);
  h.section("Demand response");
  h.raw("<table class=\"numbers\">\n");
  std::vector<std::string> head{""};
  for (const app::TariffIndicators& t : tariffs) head.push_back(t.label);
  h.header_row(head);
  // Each tariff's cell, and beside it the change against the flat tariff when there is one.
  const auto flat = std::find_if(tariffs.begin(), tariffs.end(), [](const auto& t) { return t.tariff == "flat"; });
  using I = DemandResponseIndicators;
  auto row = [&](const std::string& name, auto text, auto number) {
    h.raw("<tr><th>" + html_escape(name) + "</th>");
    for (const app::TariffIndicators& t : tariffs) {
      std::string cell = html_escape(text(t.indicators));
      const std::optional<double> v = number(t.indicators);
      const std::optional<double> base = flat != tariffs.end() ? number(flat->indicators) : std::nullopt;
      const bool is_flat = flat != tariffs.end() && &t == &*flat;
      // In per cent of a positive baseline; a difference where the baseline may be ≤ 0 (U, values).
      if (!is_flat && v && base && *base > 0)
        cell += fmt::format(" <span class=\"change\">({:+.1f} % against flat)</span>", 100 * (*v - *base) / *base);
      else if (!is_flat && v && base && !(*v == 0 && *base == 0))
        cell += fmt::format(" <span class=\"change\">({:+.6g} against flat)</span>", *v - *base);
      h.raw("<td>" + cell + "</td>");
    }
    h.raw("</tr>\n");
  };
  row(
      "peak of expected demand max_t E[D^t]" + in(u.energy),
      [](const I& r) { return fmt::format("{} (t = {})", num(r.peak_demand), r.peak_stage + 1); },
      [](const I& r) { return std::optional(r.peak_demand); });
  row(
      "average of expected demand" + in(u.energy), [](const I& r) { return num(r.average_demand); },
      [](const I& r) { return std::optional(r.average_demand); });
  row(
      "peak-to-average ratio", [](const I& r) { return num(r.peak_to_average); },
      [](const I& r) { return r.peak_to_average; });
  row(
      "energy bought Σ_t E[D^t]" + in(u.energy), [](const I& r) { return num(r.energy); },
      [](const I& r) { return std::optional(r.energy); });
  row(
      "aggregator revenue E[Σ P·D]" + in(u.money), [](const I& r) { return num(r.revenue, r.revenue_standard_error); },
      [](const I& r) { return r.revenue; });
  row(
      "average price paid" + in(u.price), [](const I& r) { return num(r.average_price); },
      [](const I& r) { return r.average_price; });
  row(
      "leader payoff U" + in(u.money), [](const I& r) { return num(r.leader_payoff); },
      [](const I& r) { return r.leader_payoff; });
  row(
      "users' total value Σ_i V_i" + in(u.money), [](const I& r) { return num(r.users_value); },
      [](const I& r) { return r.users_value; });
  row(
      "renewable surplus E[Σ max(e − D, 0)]" + in(u.energy),
      [](const I& r) { return num(r.surplus_renewable, r.surplus_standard_error); },
      [](const I& r) { return r.surplus_renewable; });
  row(
      "from controllable generation E[Σ max(D − e, 0)]" + in(u.energy),
      [](const I& r) { return num(r.controllable_energy, r.controllable_standard_error); },
      [](const I& r) { return r.controllable_energy; });
  // Each group's bill per user, where the users' demands are known (G2 and the flat tariff).
  const auto billed =
      std::find_if(tariffs.begin(), tariffs.end(), [](const auto& t) { return !t.indicators.bills.empty(); });
  if (billed != tariffs.end())
    for (std::size_t k = 0; k < billed->indicators.bills.size(); ++k) {
      const GroupBill& g = billed->indicators.bills[k];
      const auto bill = [k](const I& r) {
        return k < r.bills.size() ? std::optional(r.bills[k].per_user()) : std::nullopt;
      };
      row(
          fmt::format("bill per user, {} ({} users){}", g.group, g.users, in(u.money)),
          [&](const I& r) { return num(bill(r)); }, bill);
    }
  h.raw("</table>\n<ul class=\"notes\">\n");
  if (const app::DemandResponse* d = page.demand_response)
    h.element("li", d->flat_price_given
                        ? fmt::format("The flat tariff charges {:g}{} for every unit at every stage, the scenario's "
                                      "[baseline] flat_price.",
                                      d->flat_price, in(u.price))
                        : fmt::format("The flat tariff charges {:.6g}{} for every unit at every stage: the "
                                      "revenue-neutral price, the real-time equilibrium's expected revenue over its "
                                      "expected energy (what its energy would cost at one flat price). Each user "
                                      "answers it alone: dmax if θ_i > the price, else dmin.",
                                      d->flat_price, in(u.price)));
  h.element("li",
            "Expectations are over the renewable chain from p¹; the peak is the largest expected demand of a stage, "
            "the average its mean over the stages.");
  if (flat != tariffs.end())
    h.element("li", "(±x % against flat): the change from the flat tariff's column, in per cent of it where it is positive, else as a difference. A group's bill per user is what "
                    "its users pay in expectation, E[Σ_t P^t·d_i^t], averaged over the [[users]] group: a group "
                    "whose bill rises against flat loses by the tariff, one whose bill falls wins. Under a learned "
                    "policy of the storage game it is its evaluation's: each member's expected bill, summed over "
                    "the group's users.");
  const auto learned =
      std::find_if(tariffs.begin(), tariffs.end(), [](const auto& t) { return t.tariff == "learned"; });
  if (learned != tariffs.end()) {
    const DemandResponseIndicators& r = learned->indicators;
    h.element("li", fmt::format("Under the learned policy of the storage game the users' total demand D^t is random "
                                "also given the renewable path (mixed actions, storage levels). The revenue is exact "
                                "(from its mean and variance given the path); the surplus and the energy from "
                                "controllable generation take D^t at its mean given the path, and the exact "
                                "expectations exceed them by at most ½·E[Σ_t sd(D^t | path)] = {}{}.{}",
                                num(r.demand_spread), in(u.energy),
                                r.revenue_standard_error ? " Monte Carlo estimates: ± one standard error." : ""));
  }
  h.raw("</ul>\n");
}

// FP + MDP on the storage game G1: the run and the final policy's NashConv and values.
void learning_section(Html& h, const ReportPage& page) {
  const StorageLearning& r = *page.learning;
  const ProfileEvaluation& v = *page.learning_values;
  const UnitNames u(page.scenario->units);
  h.section("Storage game G1: fictitious play with MDP best responses");
  h.raw("<table class=\"numbers\">\n");
  h.row("iterations K", fmt::format("{} ({} variant, seed {})", r.iterations, r.variant, page.learning_seed));
  h.row("NashConv checkpoints", r.schedule);
  if (!r.nashconv.empty()) {
    const NashConvPoint& first = r.nashconv.front();
    const NashConvPoint& last = r.nashconv.back();
    for (const NashConvPoint* p : {&first, &last}) {
      const ReportedNashConv nc = reported_nashconv(p->sum_over_users, p->mean_per_user);
      h.row((p == &first ? fmt::format("NashConv at iteration {} (start): per user / summed over users", p->iteration)
                         : fmt::format("final NashConv (iteration {}): per user / summed over users", p->iteration)) +
                in(u.money),
            num(nc.mean_per_user) + " / " + num(nc.sum_over_users));
    }
    h.row("best responses of NashConv", last.method);
  }
  if (page.learning_bound)
    h.row("NashConv bound of the final policy by information relaxation, per user / summed over users" + in(u.money),
          bound_text(*page.learning_bound));
  const StorageGame& game = *page.learning_game;
  h.row("classes of identical users", fmt::format("{} ({} users)", game.classes(), game.users()));
  const std::size_t shown = std::min<std::size_t>(v.values.size(), 8);
  for (std::size_t i = 0; i < shown; ++i)
    h.row(fmt::format("value of the final policy to a member of class {} ({} user{}){}", i + 1, game.count(i),
                      game.count(i) == 1 ? "" : "s", in(u.money)),
          v.exact ? num(v.values[i]) : fmt::format("{} ± {:.2g}", num(v.values[i]), v.value_standard_errors[i]));
  if (v.values.size() > shown) h.row("values of the other classes", "in learn/learn.json and learn/classes.csv");
  if (v.leader_payoff) h.row("leader payoff U of the final policy" + in(u.money), num(v.leader_payoff));
  h.row("evaluation of the final policy",
        fmt::format("{}{}", to_string(v.method), v.exact ? " (exact)" : " (Monte Carlo)"));
  h.raw("</table>\n");
}

void figures_section(Html& h, const ReportPage& page) {
  if (page.figures.empty()) return;
  h.section("Figures");
  for (const ReportFigure& f : page.figures) {
    h.raw(fmt::format("<figure>\n<img src=\"{}\" alt=\"{}\">\n<figcaption><b>", html_escape(f.file),
                      html_escape(f.title)));
    h.text(f.title);
    h.raw(".</b> ");
    h.text(f.caption);
    if (!f.versions.empty()) {
      h.raw(" Also as");
      for (std::size_t k = 0; k < f.versions.size(); ++k) {
        const std::string& v = f.versions[k];
        std::string format = v.substr(v.rfind('.') + 1);
        std::transform(format.begin(), format.end(), format.begin(), [](unsigned char c) { return std::toupper(c); });
        h.raw(fmt::format("{} <a href=\"{}\">{}</a>", k == 0 ? "" : ",", html_escape(v), format));
      }
      h.raw(".");
    }
    h.raw("</figcaption>\n</figure>\n");
  }
}

void stages_section(Html& h, const ReportPage& page) {
  const DemandGameSolution& eq = *page.equilibrium;
  const UnitNames u(page.scenario->units);
  h.section("Equilibrium per stage game");
  h.raw("<table class=\"numbers\">\n");
  h.header_row({"t", "level", "ω" + in(u.energy), "e" + in(u.energy), "Pr(e)", "total demand D" + in(u.energy),
                "price P" + in(u.price), "controllable D − e" + in(u.energy), "NE gap" + in(u.money)});
  for (const StageOutcome& o : eq.outcomes)
    h.data_row({fmt::format("{}", o.t + 1), fmt::format("{}", o.level + 1), fmt::format("{:g}", o.omega),
                fmt::format("{:g}", o.e), fmt::format("{:.4f}", o.probability), fmt::format("{:g}", o.total_demand),
                fmt::format("{:.6f}", o.price), fmt::format("{:g}", o.controllable), num(o.ne_gap)});
  h.raw("</table>\n");
}

}  // namespace

UnitNames::UnitNames(const Units& units)
    : energy(units.energy.empty() ? "energy, units of the scenario" : units.energy),
      money(units.money.empty() ? "money, units of the scenario" : units.money),
      price(!units.money.empty() && !units.energy.empty() ? units.money + "/" + units.energy
            : units.money.empty() && units.energy.empty()
                ? "money per energy, units of the scenario"
                : (units.money.empty() ? "money" : units.money) + " per " +
                      (units.energy.empty() ? "energy" : units.energy) + ", units of the scenario"),
      stage(units.stage_length) {}

std::string html_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        // Control characters other than tab and line ends are not allowed in HTML text (a NUL
        // would reach the page raw): U+FFFD stands for them.
        if ((static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == '\x7f')
          out += "\uFFFD";
        else
          out += c;
    }
  }
  return out;
}

namespace {

/// The page's head: title, style, the summary line and the warnings.
void head(Html& h, const ReportPage& page) {
  const std::string title = "smg report: " + page.scenario->name;
  h.raw("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
  h.raw("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
  h.element("title", title);
  h.raw(fmt::format("<style>{}</style>\n</head>\n<body>\n", kStyle));
  h.element("h1", title);
  h.raw("<p class=\"meta\">");
  h.text(fmt::format(
      "{} users, {} stages × {} renewable levels. Written by smg report from {}; every number and figure "
      "comes from the result files listed at the end.",
      page.scenario->users_count(), page.scenario->chain.stages(), page.scenario->chain.levels(), page.scenario_file));
  h.raw("</p>\n");
  if (!page.warnings.empty()) {
    h.raw("<div class=\"warning\">\n");
    for (const std::string& w : page.warnings) h.element("p", "Warning: " + w);
    h.raw("</div>\n");
  }
}

/// The sections, in the order of the page (the table of contents lists them).
void sections(Html& h, const ReportPage& page) {
  if (page.equilibrium) numbers_section(h, page);
  if (page.storage_pricing) storage_pricing_section(h, page);
  if (page.indicators && !page.indicators->empty()) demand_response_section(h, page);
  if (page.learning) learning_section(h, page);
  figures_section(h, page);
  if (!page.notes.empty()) {
    h.section("Not in this report");
    h.raw("<ul class=\"notes\">\n");
    for (const std::string& n : page.notes) h.element("li", n);
    h.raw("</ul>\n");
  }
  scenario_section(h, page);
  if (page.equilibrium) stages_section(h, page);
  if (!page.files.empty()) {
    h.section("Result files");
    h.raw("<table>\n");
    for (const ReportFile& f : page.files)
      h.raw(fmt::format("<tr><td><a href=\"{0}\">{0}</a></td><td>{1}</td></tr>\n", html_escape(f.file),
                        html_escape(f.what)));
    h.raw("</table>\n");
  }
}

}  // namespace

void write_report_html(std::ostream& out, const ReportPage& page) {
  SMG_CHECK(page.scenario != nullptr && (page.equilibrium != nullptr || page.learning != nullptr), "{}",
            "a report page needs a scenario and an equilibrium or a learning result");
  SMG_CHECK((page.learning == nullptr) == (page.learning_values == nullptr) &&
                (page.learning == nullptr) == (page.learning_game == nullptr),
            "{}", "a learning result on a report page needs its evaluation and its game");
  Html titles(nullptr);  // the first pass: the sections' titles only, for the table of contents
  sections(titles, page);
  Html h(&out);
  head(h, page);
  h.raw(titles.contents());
  sections(h, page);
  h.raw("</body>\n</html>\n");
}

std::string report_html(const ReportPage& page) {
  std::ostringstream out;
  write_report_html(out, page);
  return std::move(out).str();
}

}  // namespace smg
