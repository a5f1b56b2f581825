#include "smg/results/report_html.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "heap_watch.hpp"
#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

// Two users, two stages, two levels: small enough to read the page by eye if a test fails.
constexpr const char* kScenario = R"(
name = "tiny <b>&amp; 'quoted'"
[renewables]
forecast = [10, 12]
levels = [2, -2]
transition = [[0.5, 0.5], [0.25, 0.75]]
[pricing]
alpha = 1.5
beta = 1.5
gamma1 = 1
gamma2 = 1
[[users]]
count = 2
dmax = 3
theta = [0.9, 1.1]
)";

TEST(HtmlEscape, EscapesTheFiveSpecialCharacters) {
  EXPECT_EQ(html_escape(R"(a<b>&"c"'d')"), "a&lt;b&gt;&amp;&quot;c&quot;&#39;d&#39;");
  EXPECT_EQ(html_escape("θ = 1.1, ê^t"), "θ = 1.1, ê^t");  // UTF-8 passes through
  // Issue 25.5: control characters (a NUL in [units] built in code) never reach the page raw.
  EXPECT_EQ(html_escape(std::string("kW\0h\x1b\x7f\tx", 8)), "kW\uFFFDh\uFFFD\uFFFD\tx");
}

TEST(ReportHtml, EscapesTheScenarioNameAndShowsFiguresFilesAndNotes) {
  const Scenario scenario = parse_scenario(kScenario, "tiny.toml");
  const DemandGameSolver solver(scenario);
  const DemandGameSolution eq = solver.solve(scenario.pricing, DemandGameOptions{});
  ReportPage page;
  page.scenario_file = "tiny.toml";
  page.scenario = &scenario;
  page.equilibrium = &eq;
  page.figures = {{"figures/a.png", "Figure <A>", "caption & more", {"figures/a.svg"}}};
  page.files = {{"solve/stages.csv", "per stage"}};
  page.notes = {"left out: x"};
  const std::string html = report_html(page);
  EXPECT_EQ(html.find("<b>&amp;"), std::string::npos) << "the name must be escaped";
  EXPECT_NE(html.find("tiny &lt;b&gt;&amp;amp; &#39;quoted&#39;"), std::string::npos);
  EXPECT_NE(html.find("<img src=\"figures/a.png\" alt=\"Figure &lt;A&gt;\">"), std::string::npos);
  EXPECT_NE(html.find("caption &amp; more Also as <a href=\"figures/a.svg\">SVG</a>."), std::string::npos);
  EXPECT_NE(html.find("<a href=\"solve/stages.csv\">"), std::string::npos);
  EXPECT_NE(html.find("<li>left out: x</li>"), std::string::npos);
  // Without FIP or a pricing search their columns are absent.
  EXPECT_EQ(html.find("FIP at the scenario"), std::string::npos);
  EXPECT_EQ(html.find("leader's best prices"), std::string::npos);
  // One row per stage game in the per-stage table, plus its header.
  const std::size_t table = html.find("<h2>Equilibrium per stage game</h2>");
  ASSERT_NE(table, std::string::npos);
  const std::string rest = html.substr(table, html.find("</table>", table) - table);
  std::size_t rows = 0;
  for (std::size_t at = rest.find("<tr>"); at != std::string::npos; at = rest.find("<tr>", at + 1)) ++rows;
  EXPECT_EQ(rows, 1u + 2u * 2u);
  EXPECT_EQ(html.rfind("</html>\n"), html.size() - 8);
}

TEST(ReportHtml, NeedsAScenarioAndAnEquilibrium) { EXPECT_THROW(report_html(ReportPage{}), Error); }

TEST(UnitNames, NameTheScenariosUnitsOrSayTheyAreTheScenarios) {
  const UnitNames none(Units{});
  EXPECT_EQ(none.energy, "energy, units of the scenario");
  EXPECT_EQ(none.money, "money, units of the scenario");
  EXPECT_EQ(none.price, "money per energy, units of the scenario");
  const UnitNames all(Units{"kWh", "EUR", "15 min"});
  EXPECT_EQ(all.energy, "kWh");
  EXPECT_EQ(all.price, "EUR/kWh");
  EXPECT_EQ(all.stage, "15 min");
  EXPECT_EQ(none.stage, "");
  EXPECT_EQ(UnitNames(Units{"MWh", "", ""}).price, "money per MWh, units of the scenario");
}

// Warnings first, the demand-response table with one column per tariff, units on the tables.
TEST(ReportHtml, ShowsWarningsDemandResponseAndUnits) {
  Scenario scenario = parse_scenario(kScenario, "tiny.toml");
  scenario.units = Units{"kWh", "EUR", "1 h"};
  const DemandGameSolution eq = DemandGameSolver(scenario).solve(scenario.pricing, DemandGameOptions{});
  DemandResponseIndicators rtp;
  rtp.expected_demand = {4, 2};
  rtp.peak_demand = 4;
  rtp.average_demand = 3;
  rtp.peak_to_average = 4.0 / 3;
  rtp.revenue = 7.25;
  DemandResponseIndicators flat = rtp;
  flat.peak_to_average = 1;
  flat.revenue.reset();
  DemandResponseIndicators learned = rtp;  // a Monte Carlo evaluation of a storage game's policy
  learned.revenue_standard_error = 0.5;
  learned.surplus_renewable = 1;
  learned.surplus_standard_error = 0.25;
  learned.demand_spread = 0.125;
  const std::vector<app::TariffIndicators> tariffs = {
      {"rtp", "real-time <pricing>", rtp}, {"flat", "flat", flat}, {"learned", "learned", learned}};
  ReportPage page;
  page.scenario_file = "tiny.toml";
  page.scenario = &scenario;
  page.equilibrium = &eq;
  page.indicators = &tariffs;
  page.warnings = {"the best point lies on the grid's edge"};
  const std::string html = report_html(page);
  const std::size_t warning = html.find("<div class=\"warning\">");
  ASSERT_NE(warning, std::string::npos);
  EXPECT_LT(warning, html.find("<h2>Key numbers</h2>"));
  EXPECT_NE(html.find("<p>Warning: the best point lies on the grid&#39;s edge</p>"), std::string::npos);
  const std::size_t table = html.find("<h2>Demand response</h2>");
  ASSERT_NE(table, std::string::npos);
  const std::string rest = html.substr(table, html.find("</table>", table) - table);
  EXPECT_NE(rest.find("<th>real-time &lt;pricing&gt;</th><th>flat</th><th>learned</th>"), std::string::npos) << rest;
  // Beside each column but the flat one, the change against flat: 4/3 against 1.
  const std::string against = " <span class=\"change\">(+33.3 % against flat)</span>";
  EXPECT_NE(rest.find("<tr><th>peak-to-average ratio</th><td>1.33333" + against + "</td><td>1</td><td>1.33333" +
                      against + "</td></tr>"),
            std::string::npos)
      << rest;
  EXPECT_NE(rest.find("<tr><th>aggregator revenue E[Σ P·D] (EUR)</th><td>7.25</td><td>–</td><td>7.25 ± 0.5</td></tr>"),
            std::string::npos)
      << rest;
  EXPECT_NE(rest.find("<tr><th>renewable surplus E[Σ max(e − D, 0)] (kWh)</th><td>–</td><td>–</td><td>1 ± "
                      "0.25</td></tr>"),
            std::string::npos)
      << rest;
  EXPECT_NE(html.find("exceed them by at most ½·E[Σ_t sd(D^t | path)] = 0.125 (kWh). Monte Carlo estimates: ± one "
                      "standard error."),
            std::string::npos);
  EXPECT_NE(rest.find("(t = 1)"), std::string::npos);
  EXPECT_NE(html.find("<th>price P (EUR/kWh)</th>"), std::string::npos);
  EXPECT_NE(html.find("2 (each 1 h)"), std::string::npos);
  EXPECT_EQ(html.find("units of the scenario"), std::string::npos);
}

// The table of contents comes before the first section and links every section's heading,
// in the page's order.
TEST(ReportHtml, TheContentsLinkEverySectionInOrder) {
  const Scenario scenario = parse_scenario(kScenario, "tiny.toml");
  const DemandGameSolution eq = DemandGameSolver(scenario).solve(scenario.pricing, DemandGameOptions{});
  ReportPage page;
  page.scenario_file = "tiny.toml";
  page.scenario = &scenario;
  page.equilibrium = &eq;
  page.files = {{"solve/stages.csv", "per stage"}};
  page.notes = {"left out: x"};
  const std::string html = report_html(page);
  const std::size_t nav = html.find("<nav class=\"contents\">"), nav_end = html.find("</nav>");
  ASSERT_NE(nav, std::string::npos);
  ASSERT_LT(nav_end, html.find("<h2>"));
  std::size_t at = nav_end, sections = 0;
  for (std::size_t link = html.find("<li><a href=\"#", nav); link < nav_end;
       link = html.find("<li><a href=\"#", link + 1), ++sections) {
    const std::size_t id_start = link + 14, id_end = html.find('"', id_start);
    const std::string id = html.substr(id_start, id_end - id_start);
    const std::size_t title_start = id_end + 2, title_end = html.find("</a>", title_start);
    const std::string title = html.substr(title_start, title_end - title_start);
    const std::size_t anchor = html.find("<a id=\"" + id + "\"></a><h2>" + title + "</h2>");
    ASSERT_NE(anchor, std::string::npos) << id << " " << title;
    EXPECT_GT(anchor, at) << title;  // in the page's order
    at = anchor;
  }
  std::size_t headings = 0;
  for (std::size_t h = html.find("<h2>"); h != std::string::npos; h = html.find("<h2>", h + 1)) ++headings;
  EXPECT_EQ(sections, headings);
  EXPECT_GE(sections, 3u);
}

#if SMG_GLIBC_HEAP
// The page grows with the scenario (a row per stage game, the forecast): 3,000 stages × 7 levels
// give a page of about 2.6 MB, written section by section without growing the heap; the page
// built whole (report_html's string) grew it by more than its text.
TEST(ReportHtml, APageOfManyStageGamesIsWrittenSectionBySection) {
  std::string forecast, rows;
  for (int t = 0; t < 3000; ++t) forecast += (t ? ", " : "") + std::to_string(10 + t % 7);
  for (int l = 0; l < 7; ++l)
    rows += std::string(l ? ", " : "") + R"(["1/7", "1/7", "1/7", "1/7", "1/7", "1/7", "1/7"])";
  const Scenario scenario = parse_scenario("[renewables]\nforecast = [" + forecast +
                                               "]\nlevels = [3, 2, 1, 0, -1, -2, -3]\ntransition = [" + rows +
                                               "]\n[pricing]\nalpha = 1.5\nbeta = 1.5\ngamma1 = 1\ngamma2 = 1\n"
                                               "[[users]]\ncount = 2\ndmax = 3\ntheta = [0.9, 1.1]\n",
                                           "long.toml");
  const DemandGameSolution eq = DemandGameSolver(scenario).solve(scenario.pricing, DemandGameOptions{});
  ReportPage page;
  page.scenario_file = "long.toml";
  page.scenario = &scenario;
  page.equilibrium = &eq;
  page.files = {{"solve/stages.csv", "per stage"}};
  testing::HeapWatch streamed;
  {
    std::ostream out(&streamed);
    write_report_html(out, page);
  }
  EXPECT_GT(streamed.written(), std::size_t{2} << 20);
  EXPECT_LT(streamed.growth(), std::size_t{1} << 20) << "written " << streamed.written();
  testing::HeapWatch built;
  {
    std::ostream out(&built);
    out << report_html(page);
  }
  EXPECT_EQ(built.written(), streamed.written());
  EXPECT_GT(built.growth(), built.written());
}
#endif

}  // namespace
}  // namespace smg
