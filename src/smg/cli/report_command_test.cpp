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

const char* const kPython = "/usr/bin/python3";
const char* const kChromium = "/usr/bin/chromium";

/// One report of Example 2 + 4 for the whole suite (under ctest the fixture example2 of
/// CMakeLists.txt, run once for all its tests).
class ReportCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>();
    shared_ = std::make_unique<SharedReport>(shared_report(
        "example2", {"report", source_path("scenarios/example2_50_users.toml"), "--quiet"}, dir_->path()));
  }
  static void TearDownTestSuite() {
    shared_.reset();
    dir_.reset();
  }
  static fs::path report() { return shared_->dir; }
  static const CliResult& result() { return shared_->result; }

  /// Runs the plotting script directly.
  static CliResult plot(const std::string& args) {
    return run_command(std::string(kPython) + " " + quote(source_path("python/smg/plots.py")) + " " + args);
  }

 private:
  static std::unique_ptr<TempDir> dir_;
  static std::unique_ptr<SharedReport> shared_;
};

std::unique_ptr<TempDir> ReportCommand::dir_;
std::unique_ptr<SharedReport> ReportCommand::shared_;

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
  // Nothing half-written is left behind (atomic writes use hidden temporary files).
  for (const auto& entry : fs::recursive_directory_iterator(report()))
    EXPECT_NE(entry.path().filename().string().front(), '.') << entry.path();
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

/// Runs Python code that has `plots`, the plotting module imported from its file (without
/// the compiled smg module), and `report`, the report's directory.
CliResult python_with_plots(const fs::path& report, const std::string& code) {
  TempDir work;
  write_text(work / "check.py",
             "import importlib.util, sys\n"
             "spec = importlib.util.spec_from_file_location('plots', sys.argv[1])\n"
             "plots = importlib.util.module_from_spec(spec)\n"
             "spec.loader.exec_module(plots)\n"
             "report = sys.argv[2]\n" +
                 code);
  return run_command(fmt::format("{} {} {} {}", kPython, quote(work / "check.py"),
                                 quote(source_path("python/smg/plots.py")), quote(report)));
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
  EXPECT_EQ(doc["tariffs"][2]["tariff"], "flat");
  EXPECT_NEAR(doc["tariffs"][2]["revenue"].get<double>(), 7 * flat_price * flat_demand, 1e-9);
  // The page's table shows them, with the units.
  const std::string html = read_text(report() / "index.html");
  EXPECT_NE(html.find("<h2>Demand response</h2>"), std::string::npos);
  EXPECT_NE(html.find(fmt::format("<td>{:.6g}</td>", peak / (sum / 7))), std::string::npos);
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

TEST_F(ReportCommand, FiguresAreModuleFunctionsReturningFigures) {
  ASSERT_EQ(result().exit_code, 0) << result().err;
  const CliResult r = python_with_plots(report(), R"(
import os
from matplotlib.figure import Figure
solve, price, demand = (os.path.join(report, d) for d in ("solve", "price", "demand_response"))
figures = [plots.stages(solve, price), plots.renewables(solve), plots.theta_demand(solve, (3, -20)),
           plots.demand_response(demand), plots.demand_curve(demand, solve, price), plots.leader_payoff(price),
           plots.fip_convergence(os.path.join(report, "fip"))]
assert all(isinstance(f, Figure) for f in figures)
print(figures[0].axes[0].get_ylabel().replace("\n", " "))
print(figures[0].axes[-1].get_xlabel())
# The 3 x 3 heat map has a value in every cell and its colour bar.
heat = figures[5]
print(len(heat.axes), len(heat.axes[0].texts))
try:
    plots.stages(os.path.join(report, "nowhere"))
except plots.InputError as e:
    print("InputError", "nowhere/stages.csv: is missing" in str(e))
)");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "total demand $D^t$ (energy, units of the scenario)\nstage t\n2 9\nInputError True\n");
}

// Heat maps of growing grids: the values appear only when every one fits its cell, never
// overlapping; the colour bar is always there; the best point on an edge is said.
TEST_F(ReportCommand, HeatMapStaysReadableAtAnyGridSize) {
  const CliResult r = python_with_plots(report(), R"(
import json, os, tempfile
from matplotlib.backends.backend_agg import FigureCanvasAgg
for rows, cols in [(3, 3), (8, 11), (20, 24), (60, 80)]:
    d = tempfile.mkdtemp()
    alphas, betas = [19 + k for k in range(rows)], [10 + 0.5 * k for k in range(cols)]
    with open(os.path.join(d, "grid.csv"), "w") as f:
        f.write("alpha,beta,leader_payoff,ne_gap\n")
        for a in alphas:
            for b in betas:
                f.write(f"{a},{b},{-12345.678 + 3 * a - b},\n")
    best = {"alpha": alphas[-1], "beta": betas[0], "leader_payoff": -12345.678 + 3 * alphas[-1] - betas[0],
            "on_grid_edge": ["alpha_max", "beta_min"]}
    with open(os.path.join(d, "price.json"), "w") as f:
        json.dump({"best": best}, f)
    fig = plots.leader_payoff(d)
    ax = fig.axes[0]
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    boxes = [t.get_window_extent(renderer) for t in ax.texts]
    overlap = any(a.overlaps(b) for i, a in enumerate(boxes) for b in boxes[i + 1:])
    cell = ax.get_window_extent(renderer).width / cols
    wider = any(b.width > cell for b in boxes)
    legend = ax.get_legend().get_texts()[0].get_text()
    print(rows, cols, len(fig.axes), len(ax.texts), overlap, wider, "on the grid's edge (the largest α" in legend)
)");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream lines(r.out);
  int cases = 0;
  for (int rows, cols, axes, texts; lines >> rows >> cols >> axes >> texts;) {
    std::string overlap, wider, edge;
    lines >> overlap >> wider >> edge;
    ++cases;
    EXPECT_EQ(axes, 2) << rows << " × " << cols << ": the heat map and its colour bar";
    EXPECT_TRUE(texts == 0 || texts == rows * cols) << rows << " × " << cols << ": " << texts << " labels";
    EXPECT_EQ(overlap, "False") << rows << " × " << cols << ": labels overlap";
    EXPECT_EQ(wider, "False") << rows << " × " << cols << ": a label is wider than its cell";
    EXPECT_EQ(edge, "True") << rows << " × " << cols << ": the best point on the edge is not said";
    if (rows == 3) {
      EXPECT_EQ(texts, 9) << "a 3 × 3 grid has room for its values";
    }
    if (cols == 80) {
      EXPECT_EQ(texts, 0) << "80 columns of 6-digit values cannot fit 7 inches";
    }
  }
  EXPECT_EQ(cases, 4) << r.out;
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
    if (!entry.is_regular_file() || entry.path().filename() == "index.html") continue;  // the page links the PDFs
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
  fs::create_directories(dir / "r");
  write_text(dir / "r/index.html", "an old page");
  const CliResult r = run_smg("report " + quote(source_path("scenarios/example2_50_users.toml")) + " --out " +
                              quote(dir / "r") + " --plotter " + quote(dir / "broken.py") + " --quiet");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("broken plotter"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("smg: error: the plotting script"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("exit status 2"), std::string::npos) << r.err;
  // The directory is replaced whole or not at all: the earlier report, and nothing else.
  EXPECT_EQ(read_text(dir / "r/index.html"), "an old page");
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

// The plotting script on a copy of the report's results, each broken in one way.
TEST_F(ReportCommand, PlottingScriptNamesAMissingOrMalformedFile) {
  ASSERT_EQ(result().exit_code, 0) << result().err;
  struct Case {
    std::string name;
    std::string file;     // relative to the copy; "" = remove it
    std::string content;  // new content, or "" to remove the file
    std::string args;     // script arguments after --out; {} is the copy
    std::vector<std::string> message;
  };
  const std::string stages = read_text(report() / "solve/stages.csv");
  std::string bad_price = stages;
  {
    // Second data row (file line 3): its price becomes "abc".
    std::size_t line3 = bad_price.find('\n', bad_price.find('\n') + 1) + 1;
    std::size_t end = bad_price.find('\n', line3);
    std::string row = bad_price.substr(line3, end - line3);
    std::vector<std::string> cells;
    std::stringstream cs(row);
    for (std::string c; std::getline(cs, c, ',');) cells.push_back(c);
    cells[6] = "abc";  // t,level,omega,e,probability,total_demand,price
    std::string joined;
    for (std::size_t k = 0; k < cells.size(); ++k) joined += (k ? "," : "") + cells[k];
    bad_price.replace(line3, end - line3, joined);
  }
  std::string short_grid = read_text(report() / "price/grid.csv");
  short_grid.erase(short_grid.rfind('\n', short_grid.size() - 2) + 1);  // drop the last point
  std::string no_dv;
  {
    std::istringstream in(read_text(report() / "fip/fip_trace.csv"));
    for (std::string line; std::getline(in, line);) {
      std::size_t cut = 0;
      for (int commas = 0; commas < 5 && cut != std::string::npos; ++commas) cut = line.find(',', cut + 1);
      no_dv += line.substr(0, cut) + "\n";
    }
  }
  // Learning results of a short smg learn run on Example 3, broken the same way.
  TempDir learned;
  const CliResult learn = run_smg("learn " + quote(source_path("scenarios/example3_3_users.toml")) +
                                  " --iterations 20 --out " + quote(learned / "learn"));
  ASSERT_EQ(learn.exit_code, 0) << learn.err;
  const std::string actions = read_text(learned / "learn/action_probabilities.csv");
  std::string bad_probability = actions;
  {
    const std::size_t line2 = bad_probability.find('\n') + 1;
    const std::size_t cut = bad_probability.rfind(',', bad_probability.find('\n', line2)) + 1;
    bad_probability.replace(cut, bad_probability.find('\n', line2) - cut, "1.5");
  }
  std::string lost_row = actions;
  lost_row.erase(lost_row.find('\n') + 1, lost_row.find('\n', lost_row.find('\n') + 1) - lost_row.find('\n'));
  const std::vector<Case> cases = {
      {"nashconv.csv of the old format",
       "learn/nashconv.csv",
       "iteration,value,method\n1,0.5,tree\n",
       "--learn {}/learn --figures nashconv",
       {"learn/nashconv.csv: has no column nashconv"}},
      {"negative NashConv",
       "learn/nashconv.csv",
       "iteration,nashconv_sum_over_users,nashconv_mean_per_user,method\n0,3,1,m\n1,1.5,0.5,m\n2,-0.3,-0.1,m\n",
       "--learn {}/learn --figures nashconv",
       {"learn/nashconv.csv: line 4, column nashconv_mean_per_user: NashConv -0.1 is negative"}},
      {"NashConv not a number",
       "learn/nashconv.csv",
       "iteration,nashconv_sum_over_users,nashconv_mean_per_user,method\n0,3,x,m\n",
       "--learn {}/learn --figures nashconv",
       {"learn/nashconv.csv: line 2, column nashconv_mean_per_user: \"x\" is not a finite number"}},
      {"missing nashconv.csv",
       "learn/nashconv.csv",
       "",
       "--learn {}/learn --figures nashconv",
       {"learn/nashconv.csv: is missing"}},
      {"missing action_probabilities.csv",
       "learn/action_probabilities.csv",
       "",
       "--learn {}/learn --figures action_probabilities",
       {"learn/action_probabilities.csv: is missing"}},
      {"probability above 1",
       "learn/action_probabilities.csv",
       bad_probability,
       "--learn {}/learn --figures action_probabilities",
       {"learn/action_probabilities.csv: line 2, column probability: 1.5 is not a probability in [0, 1]"}},
      {"a lost row",
       "learn/action_probabilities.csv",
       lost_row,
       "--learn {}/learn --figures action_probabilities",
       {"learn/action_probabilities.csv: class 1, t 1, level 1, b 0: action (0, 0) is not recorded at the same "
        "iterations"}},
      {"action_probabilities.csv without column b",
       "learn/action_probabilities.csv",
       "iteration,class,t,level,omega,d,c,probability\n0,1,1,1,2,0,0,1\n",
       "--learn {}/learn --figures action_probabilities",
       {"learn/action_probabilities.csv: has no column b"}},
      {"missing storage_profile.csv",
       "learn/storage_profile.csv",
       "",
       "--learn {}/learn --figures storage_profile",
       {"learn/storage_profile.csv: is missing"}},
      {"storage_profile.csv without column soc",
       "learn/storage_profile.csv",
       "class,count,bmax,t,level,omega,e,probability,charge,discharge,lost,curtailed,generation,storage_cost,price,"
       "loss_value\n1,2,1,1,1,0,10,1,0,0,0,0,0,0,1,0\n",
       "--learn {}/learn --figures storage_profile",
       {"learn/storage_profile.csv: has no column soc"}},
      {"negative loss",
       "learn/storage_profile.csv",
       "class,count,bmax,t,level,omega,e,probability,soc,charge,discharge,lost,curtailed,generation,storage_cost,"
       "price,loss_value\n1,2,1,1,1,0,10,1,0,0,0,-0.5,0,0,0,1,0\n",
       "--learn {}/learn --figures storage_profile",
       {"learn/storage_profile.csv: line 2, column lost: -0.5 is negative"}},
      {"missing stages.csv", "solve/stages.csv", "", "--solve {}/solve", {"solve/stages.csv: is missing"}},
      {"empty stages.csv", "solve/stages.csv", "\n", "--solve {}/solve", {"solve/stages.csv: is empty"}},
      {"non-number",
       "solve/stages.csv",
       bad_price,
       "--solve {}/solve",
       {"solve/stages.csv: line 3, column price: \"abc\" is not a finite number"}},
      {"stages.csv without level",
       "solve/stages.csv",
       "t,omega,e,probability,total_demand,price,controllable\n1,0,1,1,1,1,0\n",
       "--solve {}/solve",
       {"solve/stages.csv: has no column level"}},
      {"not a NumPy file",
       "solve/demands.npy",
       "user,theta,value\n1,1.0,0.5\n",
       "--solve {}/solve --figures theta_demand",
       {"solve/demands.npy: is not a valid NumPy .npy file"}},
      {"missing theta.npy",
       "solve/theta.npy",
       "",
       "--solve {}/solve --figures theta_demand",
       {"solve/theta.npy: is missing"}},
      {"missing load_curves.csv",
       "demand_response/load_curves.csv",
       "",
       "--demand-response {}/demand_response --figures demand_response",
       {"demand_response/load_curves.csv: is missing"}},
      {"load curves of a tariff without indicators",
       "demand_response/load_curves.csv",
       "tariff,t,expected_demand,expected_price,expected_renewable\nhourly,1,1,1,1\n",
       "--demand-response {}/demand_response --figures demand_response",
       {"demand_response/indicators.json: has no indicators of tariff hourly"}},
      {"an unknown grid edge",
       "price/price.json",
       "{\"best\": {\"alpha\": 19, \"beta\": 19, \"leader_payoff\": 1, \"on_grid_edge\": [\"left\"]}}",
       "--price {}/price",
       {"price/price.json: best.on_grid_edge is [\"left\"], must list some of"}},
      {"no per-user dV",
       "fip/fip_trace.csv",
       no_dv,
       "--fip {}/fip",
       {"fip/fip_trace.csv: has no per-user columns dv_1..dv_n"}},
      {"grid with a hole", "price/grid.csv", short_grid, "--price {}/price", {"price/grid.csv: is not a full grid"}},
      {"invalid JSON", "price/price.json", "{\"best\": ", "--price {}/price", {"price/price.json: is not valid JSON"}},
      {"JSON without best", "price/price.json", "{}", "--price {}/price", {"price/price.json: has no key \"best\""}},
  };
  // Every case in one Python process (plots.main with the case's arguments, its stderr and exit
  // status caught), not a process and a matplotlib import per case.
  std::vector<std::unique_ptr<TempDir>> copies;
  nlohmann::json argvs = nlohmann::json::array();
  for (const Case& c : cases) {
    const TempDir& copy = *copies.emplace_back(std::make_unique<TempDir>());
    for (const char* sub : {"solve", "fip", "price", "demand_response"})
      fs::copy(report() / sub, copy / sub, fs::copy_options::recursive);
    fs::copy(learned / "learn", copy / "learn", fs::copy_options::recursive);
    if (c.content.empty())
      fs::remove(copy / c.file);
    else
      write_text(copy / c.file, c.content);
    nlohmann::json argv = {"--out", (copy / "figures").string()};
    std::istringstream words(c.args);
    for (std::string w; words >> w;) {
      if (const std::size_t at = w.find("{}"); at != std::string::npos) w.replace(at, 2, copy.path().string());
      argv.push_back(w);
    }
    argvs.push_back(argv);
  }
  TempDir work;
  write_text(work / "cases.json", argvs.dump());
  const CliResult r = python_with_plots(report(), fmt::format(R"(
import contextlib, io, json, traceback
results = []
for argv in json.load(open({})):
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        try:
            status = plots.main(argv)
        except SystemExit as e:
            status = e.code
        except Exception:
            status = -1
            traceback.print_exc()
    results.append({{"status": status, "err": err.getvalue()}})
print(json.dumps(results))
)",
                                                              "'" + (work / "cases.json").string() + "'"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json results = nlohmann::json::parse(r.out);
  ASSERT_EQ(results.size(), cases.size());
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    const std::string err = results[k]["err"].get<std::string>();
    EXPECT_EQ(results[k]["status"], 2) << c.name << ": " << err;
    for (const std::string& m : c.message)
      EXPECT_NE(err.find(copies[k]->path().string() + "/" + m), std::string::npos) << c.name << ": " << err;
    EXPECT_EQ(err.find("Traceback"), std::string::npos) << c.name << ": " << err;
  }
}

TEST_F(ReportCommand, PlottingScriptRejectsBadArguments) {
  const CliResult none = plot("--out /tmp/unused-smg-figures");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("nothing to draw"), std::string::npos) << none.err;
  const CliResult unknown = plot("--out /tmp/unused-smg-figures --solve /tmp --figures heat");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("--figures: heat unknown"), std::string::npos) << unknown.err;
  EXPECT_FALSE(fs::exists("/tmp/unused-smg-figures"));
}

}  // namespace
}  // namespace smg::testing
