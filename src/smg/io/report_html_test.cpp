#include "smg/io/report_html.hpp"

#include <gtest/gtest.h>

#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/io/scenario_file.hpp"
#include "smg/model/error.hpp"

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
}

TEST(ReportHtml, EscapesTheScenarioNameAndShowsFiguresFilesAndNotes) {
  const Scenario scenario = parse_scenario(kScenario, "tiny.toml");
  const DemandGameSolver solver(scenario);
  const DemandGameSolution eq = solver.solve(scenario.pricing, DemandGameOptions{});
  ReportPage page;
  page.scenario_file = "tiny.toml";
  page.scenario = &scenario;
  page.equilibrium = &eq;
  page.figures = {{"figures/a.png", "Figure <A>", "caption & more"}};
  page.files = {{"solve/stages.csv", "per stage"}};
  page.notes = {"left out: x"};
  const std::string html = report_html(page);
  EXPECT_EQ(html.find("<b>&amp;"), std::string::npos) << "the name must be escaped";
  EXPECT_NE(html.find("tiny &lt;b&gt;&amp;amp; &#39;quoted&#39;"), std::string::npos);
  EXPECT_NE(html.find("<img src=\"figures/a.png\" alt=\"Figure &lt;A&gt;\">"), std::string::npos);
  EXPECT_NE(html.find("caption &amp; more"), std::string::npos);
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

}  // namespace
}  // namespace smg
