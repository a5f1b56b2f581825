// smg report on the bundled Example 2 + 4: every file, valid images, a page that links
// only what exists and renders in headless Chromium; the plotting script's errors.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <regex>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "report_checks.hpp"

namespace smg::testing {
namespace {

namespace fs = std::filesystem;

const char* const kChromium = "/usr/bin/chromium";

/// One report of Example 2 + 4 for the whole suite (under ctest the fixture example2 of
/// CMakeLists.txt, run once for all its tests).
class ReportCommand : public SharedReportSuite<Example2Report> {};

const std::vector<std::string> kFigures = {"figures/stages.png",          "figures/renewables.png",
                                           "figures/demand_response.png", "figures/demand_curve.png",
                                           "figures/theta_demand.png",    "figures/fip_convergence.png",
                                           "figures/leader_payoff.png"};

TEST_F(ReportCommand, WritesEveryExpectedFile) {
  ASSERT_EQ(result().exit_code, 0) << result().err;
  EXPECT_EQ(result().err, "");  // --quiet, and stderr is not a terminal anyway
  std::vector<std::string> expected = {"index.html",
                                       "solve/summary.json",
                                       "solve/stages.csv",
                                       "solve/demands.csv",
                                       "solve/users.csv",
                                       "solve/demands.npy",
                                       "solve/theta.npy",
                                       "solve/values.npy",
                                       "fip/summary.json",
                                       "fip/stages.csv",
                                       "fip/fip_trace.csv",
                                       "price/price.json",
                                       "price/grid.csv",
                                       "demand_response/indicators.json",
                                       "demand_response/load_curves.csv",
                                       "demand_response/demand_curve.csv"};
  expected.insert(expected.end(), kFigures.begin(), kFigures.end());
  for (const std::string& f : kFigures) expected.push_back(fs::path(f).replace_extension(".svg").string());
  for (const std::string& f : expected) {
    ASSERT_TRUE(fs::is_regular_file(report() / f)) << f;
    EXPECT_GT(fs::file_size(report() / f), 0u) << f;
  }
  // Nothing half-written is left behind (atomic writes use hidden temporary files); the one
  // hidden file is each output folder's manifest (results/atomic_file.hpp).
  for (const auto& entry : fs::recursive_directory_iterator(report())) {
    if (entry.path().filename() != ".smg-output") {
      EXPECT_NE(entry.path().filename().string().front(), '.') << entry.path();
    }
  }
  EXPECT_TRUE(fs::is_regular_file(report() / ".smg-output"));
}

TEST_F(ReportCommand, EveryFigureIsAPrintablePngAndAnSvg) {
  ASSERT_EQ(result().exit_code, 0) << result().err;
  for (const std::string& f : kFigures) {
    expect_printable_png(report() / f);
    expect_svg(report() / fs::path(f).replace_extension(".svg"));
  }
  EXPECT_FALSE(fs::exists(report() / "figures/stages.pdf"));  // PDF only with --pdf
}

TEST_F(ReportCommand, PageReferencesOnlyFilesThatExistInTheReport) {
  ASSERT_EQ(result().exit_code, 0) << result().err;
  const std::string html = read_text(report() / "index.html");
  const std::vector<std::string> refs = references(html);
  std::set<std::string> seen(refs.begin(), refs.end());
  for (const std::string& r : refs) {
    EXPECT_EQ(r.find("://"), std::string::npos) << r << " is not a relative path";
    EXPECT_NE(r.front(), '/') << r << " is not a relative path";
    EXPECT_EQ(r.find(".."), std::string::npos) << r << " leaves the report directory";
    EXPECT_TRUE(fs::is_regular_file(report() / r)) << r << " does not exist";
  }
  for (const std::string& f : kFigures) {
    EXPECT_TRUE(seen.count(f)) << f << " is not shown on the page";
    const std::string svg = fs::path(f).replace_extension(".svg").string();
    EXPECT_TRUE(seen.count(svg)) << svg << " is not linked from the page";
  }
  // No external style sheet or script: the page is self-contained.
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
}

TEST_F(ReportCommand, PageShowsTheBestPointOfTheGridAndFipsIterations) {
  ASSERT_EQ(result().exit_code, 0) << result().err;
  const std::string html = read_text(report() / "index.html");
  // The best point, found here from grid.csv on its own.
  const auto grid = read_csv(report() / "price/grid.csv");
  ASSERT_EQ(grid.size(), 1u + 9u);
  std::size_t best = 1;
  for (std::size_t k = 2; k < grid.size(); ++k)
    if (std::stod(grid[k][2]) > std::stod(grid[best][2])) best = k;
  const std::string prices = fmt::format("α = {:g}, β = {:g}", std::stod(grid[best][0]), std::stod(grid[best][1]));
  EXPECT_NE(html.find(prices), std::string::npos) << prices;
  EXPECT_NE(html.find(fmt::format("{:.6g}", std::stod(grid[best][2]))), std::string::npos);
  // FIP's iterations: the rows of its trace.
  const auto trace = read_csv(report() / "fip/fip_trace.csv");
  EXPECT_NE(html.find(fmt::format("{} (converged)", trace.size() - 1)), std::string::npos);
  // The scenario's own equilibrium: its U from summary.json.
  const auto summary = nlohmann::json::parse(read_text(report() / "solve/summary.json"));
  EXPECT_NE(html.find(fmt::format("{:.6g}", summary["leader_payoff"].get<double>())), std::string::npos);
}

/// A CSV header's columns by name.
std::map<std::string, std::size_t> header_index(const std::vector<std::string>& header) {
  std::map<std::string, std::size_t> at;
  for (std::size_t k = 0; k < header.size(); ++k) at[header[k]] = k;
  return at;
}

// The baseline and the indicators, recomputed here from the solve's files alone.
TEST_F(ReportCommand, DemandResponseAgainstTheRevenueNeutralFlatTariff) {
  ASSERT_EQ(result().exit_code, 0) << result().err;
  const auto stages = read_csv(report() / "solve/stages.csv");
  auto col = header_index(stages[0]);
  double revenue = 0, energy = 0;
  std::map<int, double> demand_at;  // E[D^t]
  for (std::size_t k = 1; k < stages.size(); ++k) {
    const double p = std::stod(stages[k][col["probability"]]), d = std::stod(stages[k][col["total_demand"]]);
    revenue += p * std::stod(stages[k][col["price"]]) * d;
    energy += p * d;
    demand_at[std::stoi(stages[k][col["t"]])] += p * d;
  }
  const double flat_price = revenue / energy;
  const auto doc = nlohmann::json::parse(read_text(report() / "demand_response/indicators.json"));
  EXPECT_EQ(doc["flat_price"]["rule"], "revenue-neutral");
  EXPECT_NEAR(doc["flat_price"]["value"].get<double>(), flat_price, 1e-12 * flat_price);
  // Under the flat price each user buys dmax = 4 if θ_i > p̄, else dmin = 0 (Example 2).
  double flat_demand = 0;
  const auto users = read_csv(report() / "solve/users.csv");
  for (std::size_t k = 1; k < users.size(); ++k) flat_demand += std::stod(users[k][1]) > flat_price ? 4 : 0;
  const auto curves = read_csv(report() / "demand_response/load_curves.csv");
  ASSERT_EQ(curves[0],
            (std::vector<std::string>{"tariff", "t", "expected_demand", "expected_price", "expected_renewable"}));
  std::size_t flat_rows = 0;
  for (const auto& row : curves)
    if (row[0] == "flat") {
      ++flat_rows;
      EXPECT_DOUBLE_EQ(std::stod(row[2]), flat_demand) << "t = " << row[1];
      EXPECT_NEAR(std::stod(row[3]), flat_price, 1e-12);
    } else if (row[0] == "rtp") {
      EXPECT_NEAR(std::stod(row[2]), demand_at[std::stoi(row[1])], 1e-9) << "t = " << row[1];
    }
  EXPECT_EQ(flat_rows, 7u);
  // Peak and PAR of the real-time equilibrium's expected load curve.
  double peak = 0, sum = 0;
  for (const auto& [t, d] : demand_at) peak = std::max(peak, d), sum += d;
  const auto& rtp = doc["tariffs"][0];
  EXPECT_EQ(rtp["tariff"], "rtp");
  EXPECT_NEAR(rtp["peak_demand"].get<double>(), peak, 1e-9);
  EXPECT_NEAR(rtp["peak_to_average"].get<double>(), peak / (sum / 7), 1e-12);
  EXPECT_NEAR(rtp["revenue"].get<double>(), revenue, 1e-9);
  EXPECT_EQ(doc["tariffs"][1]["tariff"], "rtp_best");
  // The per-stage rule at its exact optimum over the grid's box holds the study rule's points
  // (α_t = α for every t): it is worth at least the best grid point's U.
  EXPECT_EQ(doc["tariffs"][2]["tariff"], "rtp_per_stage_best");
  EXPECT_GE(doc["tariffs"][2]["leader_payoff"].get<double>(), doc["tariffs"][1]["leader_payoff"].get<double>());
  const auto& flat = doc["tariffs"][3];
  EXPECT_EQ(flat["tariff"], "flat");
  EXPECT_NEAR(flat["revenue"].get<double>(), 7 * flat_price * flat_demand, 1e-9);
  // The time-of-use tariff at its exact optimum on the default blocks (1-2, 3-4, 5-7): a flat
  // tariff is one of its tariffs (every block at the same price), so it is worth at least flat's U.
  const auto& tou = doc["tariffs"][4];
  EXPECT_EQ(tou["tariff"], "tou_best");
  ASSERT_EQ(tou["optimum"]["blocks"].size(), 3u);
  EXPECT_EQ(tou["optimum"]["blocks"][1]["first_stage"], 3);
  EXPECT_GE(tou["leader_payoff"].get<double>(), flat["leader_payoff"].get<double>());
  EXPECT_LE(tou["leader_payoff"].get<double>(), tou["optimum"]["supremum"].get<double>());
  bool tou_curve = false;
  for (const auto& row : curves)
    if (row[0] == "tou_best") tou_curve = true;
  EXPECT_TRUE(tou_curve) << "load_curves.csv draws every tariff";
  // The page's table shows them, with the units.
  const std::string html = read_text(report() / "index.html");
  EXPECT_NE(html.find("<h2>Demand response</h2>"), std::string::npos);
  // The real-time column says its change against the flat tariff's.
  const double par = peak / (sum / 7), flat_par = flat["peak_to_average"].get<double>();
  EXPECT_NE(html.find(fmt::format("<td>{:.6g} <span class=\"change\">({:+.1f} % against flat)</span></td>", par,
                                  100 * (par - flat_par) / flat_par)),
            std::string::npos);
  // Every group's bill: the groups' bills sum to the revenue, and the page lists them per user.
  double bills = 0;
  for (const auto& b : rtp["bills"]) bills += b["total"].get<double>();
  ASSERT_FALSE(rtp["bills"].empty());
  EXPECT_NEAR(bills, revenue, 1e-9);
  EXPECT_NEAR(flat["bills"][0]["total"].get<double>(), flat["revenue"].get<double>(), 1e-9);
  EXPECT_NE(html.find("<tr><th>bill per user, users[0] ("), std::string::npos);
  EXPECT_NE(html.find("peak-to-average ratio"), std::string::npos);
  EXPECT_NE(html.find("peak of expected demand max_t E[D^t] (energy, units of the scenario)"), std::string::npos);
  EXPECT_NE(html.find(fmt::format("flat tariff at {:.6g} (revenue-neutral)", flat_price)), std::string::npos);
}

TEST_F(ReportCommand, EveryJsonResultCarriesItsMetadata) {
  ASSERT_EQ(result().exit_code, 0) << result().err;
  const std::string sha =
      nlohmann::json::parse(read_text(report() / "solve/summary.json"))["metadata"]["scenario_sha256"];
  EXPECT_EQ(sha.size(), 64u);
  for (const char* f :
       {"solve/summary.json", "fip/summary.json", "price/price.json", "demand_response/indicators.json"}) {
    const auto meta = nlohmann::json::parse(read_text(report() / f))["metadata"];
    EXPECT_EQ(meta["scenario_sha256"], sha) << f;
    EXPECT_EQ(meta["scenario_file"], source_path("scenarios/example2_50_users.toml")) << f;
    EXPECT_TRUE(meta["smg_version"].is_string()) << f;
    EXPECT_TRUE(meta["options"].is_object()) << f;
  }
  EXPECT_EQ(nlohmann::json::parse(read_text(report() / "fip/summary.json"))["metadata"]["options"]["seed"], 1);
  EXPECT_EQ(nlohmann::json::parse(read_text(report() / "solve/summary.json"))["metadata"]["options"],
            nlohmann::json({{"solver", "potential"}}));
  const auto price = nlohmann::json::parse(read_text(report() / "price/price.json"));
  EXPECT_EQ(price["metadata"]["options"]["alpha"], nlohmann::json({19, 20, 21}));
  // One name for the renewable level: `level` (1-based) with `omega` its value.
  const auto summary = nlohmann::json::parse(read_text(report() / "solve/summary.json"));
  EXPECT_EQ(summary["stages"][0]["level"], 1);
  EXPECT_EQ(summary["stages"][0]["omega"], 20);
  EXPECT_EQ(read_csv(report() / "solve/stages.csv")[0][1], "level");
}

// The same input gives the same bytes, figures included (PNG and SVG); with --pdf also PDFs,
// without a date.
TEST_F(ReportCommand, ReportIsByteReproducibleFiguresIncluded) {
  ASSERT_EQ(result().exit_code, 0) << result().err;
  TempDir again;
  const CliResult r = run_smg("report " + quote(source_path("scenarios/example2_50_users.toml")) + " --out " +
                              quote(again / "r") + " --quiet --pdf");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::size_t compared = 0;
  for (const auto& entry : fs::recursive_directory_iterator(report())) {
    // The page links the PDFs; the manifest lists them.
    if (!entry.is_regular_file() || entry.path().filename() == "index.html" || entry.path().filename() == ".smg-output")
      continue;
    const fs::path relative = fs::relative(entry.path(), report());
    EXPECT_TRUE(read_text(entry.path()) == read_text(again / "r" / relative)) << relative << " differs";
    ++compared;
  }
  EXPECT_GE(compared, 30u);
  for (const std::string& f : kFigures) {
    const std::string pdf = read_text(again / "r" / fs::path(f).replace_extension(".pdf"));
    EXPECT_EQ(pdf.rfind("%PDF", 0), 0u) << f;
    EXPECT_EQ(pdf.find("/CreationDate"), std::string::npos) << f;
  }
  const std::string html = read_text(again / "r/index.html");
  EXPECT_NE(html.find("<a href=\"figures/stages.pdf\">PDF</a>"), std::string::npos);
}

// A scenario with [units] and a [baseline] flat price: every axis and table says the units.
TEST_F(ReportCommand, UnitsOfTheScenarioOnTablesAndAxes) {
  TempDir dir;
  write_text(dir / "units.toml", read_text(source_path("scenarios/example2_50_users.toml")) +
                                     "\n[units]\nenergy = \"kWh\"\nmoney = \"EUR\"\nstage_length = \"1 h\"\n"
                                     "\n[baseline]\nflat_price = 1.05\n");
  // The page and the result files from the report; the figures' labels below from their module
  // functions (a stub draws the report's figures).
  const CliResult r = run_smg("report " + quote(dir / "units.toml") + " --out " + quote(dir / "r") + " --plotter " +
                              quote(stub_plotter()) + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string html = read_text(dir / "r/index.html");
  for (const char* text :
       {"leader payoff U (EUR)", "peak of expected demand max_t E[D^t] (kWh)", "average price paid (EUR/kWh)",
        "<th>price P (EUR/kWh)</th>", "7 (each 1 h)", "flat tariff at 1.05 (the scenario&#39;s [baseline] flat_price)"})
    EXPECT_NE(html.find(text), std::string::npos) << text;
  EXPECT_EQ(html.find("units of the scenario"), std::string::npos);
  const auto doc = nlohmann::json::parse(read_text(dir / "r/demand_response/indicators.json"));
  EXPECT_EQ(doc["flat_price"], nlohmann::json({{"value", 1.05}, {"rule", "scenario"}}));
  EXPECT_EQ(doc["metadata"]["units"], nlohmann::json({{"energy", "kWh"}, {"money", "EUR"}, {"stage_length", "1 h"}}));
  const CliResult labels = python_with_plots(dir / "r", R"(
import os
solve = os.path.join(report, "solve")
f = plots.stages(solve)
print(f.axes[0].get_ylabel().replace("\n", " "), "|", f.axes[1].get_ylabel().replace("\n", " "), "|",
      f.axes[-1].get_xlabel())
print(plots.leader_payoff(os.path.join(report, "price")).axes[1].get_ylabel())
print(plots.demand_response(os.path.join(report, "demand_response")).axes[1].get_ylabel().replace("\n", " "))
)");
  ASSERT_EQ(labels.exit_code, 0) << labels.err;
  EXPECT_EQ(labels.out,
            "total demand $D^t$ (kWh) | price $P(D^t, e^t)$ (EUR/kWh) | stage t (1 h each)\n"
            "leader payoff U (EUR)\n"
            "expected price E[$P^t$] (EUR/kWh)\n");
}

TEST_F(ReportCommand, SaysWhatIsLeftOut) {
  ASSERT_EQ(result().exit_code, 0) << result().err;
  EXPECT_FALSE(fs::exists(report() / "learn"));  // no storage, linear utility: no FP + MDP
  EXPECT_FALSE(fs::exists(report() / "figures/nashconv.png"));
  const std::string html = read_text(report() / "index.html");
  EXPECT_NE(html.find("the scenario has no storage (every bmax = 0) and linear utility"), std::string::npos);
  EXPECT_NE(html.find("NashConv"), std::string::npos);
  EXPECT_NE(html.find("smg learn"), std::string::npos);
  EXPECT_NE(html.find("smg chain estimate"), std::string::npos);
}

// Counts, in a screenshot, the distinct colours and the share of clearly coloured pixels
// (the page's own style is grey; the figures are what brings colour).
struct Screenshot {
  int width = 0, height = 0;
  long distinct = 0;
  double colourful = 0;
};

constexpr int kShotWidth = 1200, kShotHeight = 5000;

/// Renders `pages` side by side, each in a kShotWidth × kShotHeight frame of one page, in one
/// headless Chromium run (one browser start for every check); measures each frame's part.
std::vector<Screenshot> take_screenshots(const std::vector<fs::path>& pages, const fs::path& png) {
  TempDir work;
  std::string frames;
  for (std::size_t k = 0; k < pages.size(); ++k)
    frames += fmt::format(
        "<iframe src=\"file://{}\" style=\"position:absolute;top:0;left:{}px;width:{}px;height:{}px;border:0\" "
        "scrolling=\"no\"></iframe>\n",
        pages[k].string(), k * kShotWidth, kShotWidth, kShotHeight);
  write_text(work / "frames.html", "<!DOCTYPE html>\n<html><body style=\"margin:0\">\n" + frames + "</body></html>\n");
  TempDir profile;
  const CliResult shot = run_command(
      fmt::format("timeout 120 {} --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
                  "--disable-background-networking --disable-component-update --disable-sync --hide-scrollbars "
                  "--user-data-dir={} --screenshot={} --window-size={},{} {}",
                  kChromium, quote(profile.path()), quote(png), pages.size() * kShotWidth, kShotHeight,
                  quote("file://" + (work / "frames.html").string())));
  EXPECT_EQ(shot.exit_code, 0) << shot.err;
  write_text(work / "measure.py",
             "import sys\nimport matplotlib\nmatplotlib.use('Agg')\nimport matplotlib.image as im\nimport numpy as np\n"
             "image = im.imread(sys.argv[1])[..., :3]\n"
             "for k in range(int(sys.argv[2])):\n"
             "    a = image[:, k * int(sys.argv[3]):(k + 1) * int(sys.argv[3])]\n"
             "    q = (a * 255).round().astype(np.uint32)\n"
             "    distinct = len(np.unique((q[..., 0] << 16) | (q[..., 1] << 8) | q[..., 2]))\n"
             "    colourful = float(((a.max(axis=2) - a.min(axis=2)) > 0.1).mean())\n"
             "    print(a.shape[1], a.shape[0], distinct, colourful)\n");
  const CliResult m = run_command(
      fmt::format("{} {} {} {} {}", kPython, quote(work / "measure.py"), quote(png), pages.size(), kShotWidth));
  EXPECT_EQ(m.exit_code, 0) << m.err;
  std::vector<Screenshot> out(pages.size());
  std::istringstream in(m.out);
  for (Screenshot& s : out) in >> s.width >> s.height >> s.distinct >> s.colourful;
  return out;
}

TEST_F(ReportCommand, HeadlessChromiumRendersThePageWithItsImages) {
  ASSERT_EQ(result().exit_code, 0) << result().err;
  ASSERT_TRUE(fs::exists(kChromium)) << kChromium << " is missing: run scripts/setup.sh (Debian package chromium)";
  TempDir shots;
  // Beside the page, the same page without its figures (a copy in a directory without
  // figures/): the check below must tell the two apart, or it would not show that the images
  // render.
  fs::copy_file(report() / "index.html", shots / "index.html");
  const std::vector<Screenshot> both =
      take_screenshots({report() / "index.html", shots / "index.html"}, shots / "pages.png");
  const Screenshot &page = both[0], &bare = both[1];
  EXPECT_EQ(page.width, kShotWidth);
  EXPECT_EQ(page.height, kShotHeight);  // tall enough to reach the figures below the tables
  EXPECT_GT(page.distinct, 500) << "the screenshot is (nearly) blank";
  EXPECT_GT(page.colourful, 0.01) << "the figures do not show";
  EXPECT_GT(bare.distinct, 100) << "the page without figures did not render (its text alone has hundreds of greys)";
  // Without images the links and the warning's red border are the only colour (0.2 % here).
  EXPECT_GT(page.colourful, 10 * bare.colourful) << "with images " << page.colourful << ", without " << bare.colourful;
}

TEST_F(ReportCommand, FipIsLeftOutAboveTheUserLimitAndThePageSaysSo) {
  TempDir dir;
  // A stub writes the figures asked for; what they show is tested above.
  const CliResult r = run_smg("report " + quote(source_path("scenarios/example2_50_users.toml")) + " --out " +
                              quote(dir / "r") + " --fip-max-users 49 --plotter " + quote(stub_plotter()) + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir / "r/fip"));
  EXPECT_FALSE(fs::exists(dir / "r/figures/fip_convergence.png"));
  const std::string html = read_text(dir / "r/index.html");
  EXPECT_NE(html.find("the scenario has 50 users, more than the report&#39;s limit of 49"), std::string::npos);
  for (const std::string& ref : references(html)) EXPECT_TRUE(fs::is_regular_file(dir / "r" / ref)) << ref;
}

TEST_F(ReportCommand, AFailingPlotterLeavesTheEarlierReportAsItWas) {
  TempDir dir;
  write_text(dir / "broken.py", "import sys\nprint('broken plotter', file=sys.stderr)\nsys.exit(2)\n");
  // An earlier output of smg's (a folder of the user's is refused before the run).
  ASSERT_EQ(run_smg("solve " + quote(source_path("scenarios/example2_50_users.toml")) + " --out " + quote(dir / "r"))
                .exit_code,
            0);
  const std::string before = read_text(dir / "r/summary.json");
  const CliResult r = run_smg("report " + quote(source_path("scenarios/example2_50_users.toml")) + " --out " +
                              quote(dir / "r") + " --plotter " + quote(dir / "broken.py") + " --quiet");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("broken plotter"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("smg: error: the plotting script"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("exit status 2"), std::string::npos) << r.err;
  // The directory is replaced whole or not at all: the earlier report, and nothing else.
  EXPECT_EQ(read_text(dir / "r/summary.json"), before);
  EXPECT_FALSE(fs::exists(dir / "r/index.html"));
  EXPECT_FALSE(fs::exists(dir / "r/solve"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 2)
      << "a temporary directory is left";
}

TEST_F(ReportCommand, BadInputWritesNothing) {
  TempDir dir;
  const std::string example = quote(source_path("scenarios/example2_50_users.toml"));
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {"--theta-stage 8,0", "--theta-stage: stage 8 is not one of the scenario's, must be in 1..7"},
      {"--theta-stage 1,5", "--theta-stage: ω = 5 is not an error level; the levels are 20, 0, -20"},
      {"--plotter /nonexistent/plot.py", "--plotter: the plotting script /nonexistent/plot.py does not exist"},
      {"--python /nonexistent/python3", "--python: /nonexistent/python3 is not an executable Python"},
  };
  for (const Case& c : cases) {
    const CliResult r = run_smg("report " + example + " --out " + quote(dir / "r") + " " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;  // a flag value that does not fit: bad usage
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / "r")) << c.args;
  }
  write_text(dir / "bad.toml", "name = \"bad\"\n");
  const CliResult r = run_smg("report " + quote(dir / "bad.toml") + " --out " + quote(dir / "r"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("smg: error:"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "r"));
}

}  // namespace
}  // namespace smg::testing
