// The plotting script python/smg/plots.py on the results of the bundled Example 2 + 4's report:
// its figures as module functions, a heat map readable at any grid size, and its messages for
// missing or malformed files and bad arguments (exit 2, naming the file).
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "report_checks.hpp"

namespace smg::testing {
namespace {

namespace fs = std::filesystem;

/// The report of Example 2 + 4 that ReportCommand checks (the same ctest fixture).
class PlotsScript : public SharedReportSuite<Example2Report> {};

/// Runs the plotting script directly.
CliResult plot(const std::string& args) {
  return run_command(std::string(kPython) + " " + quote(source_path("python/smg/plots.py")) + " " + args);
}

TEST_F(PlotsScript, FiguresAreModuleFunctionsReturningFigures) {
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
TEST_F(PlotsScript, HeatMapStaysReadableAtAnyGridSize) {
  const CliResult r = python_with_plots(report(), R"(
import json, os, shutil, tempfile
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
    shutil.rmtree(d)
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

// The plotting script on a copy of the report's results, each broken in one way.
TEST_F(PlotsScript, PlottingScriptNamesAMissingOrMalformedFile) {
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

TEST_F(PlotsScript, PlottingScriptRejectsBadArguments) {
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
