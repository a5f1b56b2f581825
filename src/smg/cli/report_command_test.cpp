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

namespace smg::testing {
namespace {

namespace fs = std::filesystem;

const char* const kPython = "/usr/bin/python3";
const char* const kChromium = "/usr/bin/chromium";

std::string quote(const fs::path& p) { return "'" + p.string() + "'"; }

struct PngSize {
  bool valid = false;
  std::uint32_t width = 0, height = 0;
};

/// Checks the PNG signature, that the first chunk is a 13-byte IHDR and that the file
/// ends with the IEND chunk (so it is complete); returns the IHDR width and height.
PngSize png_size(const fs::path& p) {
  const std::string b = read_text(p);
  PngSize s;
  if (b.size() < 45 || b.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) return s;
  auto be32 = [&](std::size_t at) {
    return (std::uint32_t(std::uint8_t(b[at])) << 24) | (std::uint32_t(std::uint8_t(b[at + 1])) << 16) |
           (std::uint32_t(std::uint8_t(b[at + 2])) << 8) | std::uint32_t(std::uint8_t(b[at + 3]));
  };
  if (be32(8) != 13 || b.compare(12, 4, "IHDR") != 0) return s;
  if (b.compare(b.size() - 8, 4, "IEND") != 0) return s;
  s.valid = true;
  s.width = be32(16);
  s.height = be32(20);
  return s;
}

/// Every src="…" and href="…" of a page.
std::vector<std::string> references(const std::string& html) {
  std::vector<std::string> out;
  const std::regex attr(R"re((?:src|href)\s*=\s*"([^"]*)")re", std::regex::icase);
  for (auto it = std::sregex_iterator(html.begin(), html.end(), attr); it != std::sregex_iterator(); ++it)
    out.push_back((*it)[1].str());
  return out;
}

/// One report of Example 2 + 4 for the whole suite (it takes about a second).
class ReportCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>();
    result_ = std::make_unique<CliResult>(run_smg("report " + quote(source_path("scenarios/example2_50_users.toml")) +
                                                  " --out " + quote(report()) + " --quiet"));
  }
  static void TearDownTestSuite() {
    result_.reset();
    dir_.reset();
  }
  static fs::path report() { return *dir_ / "report"; }
  static const CliResult& result() { return *result_; }

  /// Runs the plotting script directly.
  static CliResult plot(const std::string& args) {
    return run_command(std::string(kPython) + " " + quote(source_path("python/smg_plots.py")) + " " + args);
  }

 private:
  static std::unique_ptr<TempDir> dir_;
  static std::unique_ptr<CliResult> result_;
};

std::unique_ptr<TempDir> ReportCommand::dir_;
std::unique_ptr<CliResult> ReportCommand::result_;

const std::vector<std::string> kFigures = {"figures/stages.png", "figures/renewables.png", "figures/theta_demand.png",
                                           "figures/fip_convergence.png", "figures/leader_payoff.png"};

TEST_F(ReportCommand, WritesEveryExpectedFile) {
  ASSERT_EQ(result().exit_code, 0) << result().err;
  EXPECT_EQ(result().err, "");  // --quiet, and stderr is not a terminal anyway
  std::vector<std::string> expected = {
      "index.html",       "solve/summary.json", "solve/stages.csv",  "solve/demands.csv", "solve/demands.npy",
      "fip/summary.json", "fip/stages.csv",     "fip/fip_trace.csv", "price/price.json",  "price/grid.csv"};
  expected.insert(expected.end(), kFigures.begin(), kFigures.end());
  for (const std::string& f : expected) {
    ASSERT_TRUE(fs::is_regular_file(report() / f)) << f;
    EXPECT_GT(fs::file_size(report() / f), 0u) << f;
  }
  // Nothing half-written is left behind (atomic writes use hidden temporary files).
  for (const auto& entry : fs::recursive_directory_iterator(report()))
    EXPECT_NE(entry.path().filename().string().front(), '.') << entry.path();
}

TEST_F(ReportCommand, EveryFigureIsAValidPngOfSensibleSize) {
  ASSERT_EQ(result().exit_code, 0) << result().err;
  for (const std::string& f : kFigures) {
    const PngSize s = png_size(report() / f);
    ASSERT_TRUE(s.valid) << f << " is not a complete PNG";
    EXPECT_GE(s.width, 500u) << f;
    EXPECT_LE(s.width, 2000u) << f;
    EXPECT_GE(s.height, 350u) << f;
    EXPECT_LE(s.height, 2000u) << f;
    EXPECT_GT(fs::file_size(report() / f), 10'000u) << f << " is too small to hold a drawn figure";
  }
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
  for (const std::string& f : kFigures) EXPECT_TRUE(seen.count(f)) << f << " is not shown on the page";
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

Screenshot take_screenshot(const fs::path& page, const fs::path& png) {
  TempDir profile;
  const CliResult shot = run_command(
      fmt::format("timeout 120 {} --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
                  "--disable-background-networking --disable-component-update --disable-sync --hide-scrollbars "
                  "--user-data-dir={} --screenshot={} --window-size=1200,2000 {}",
                  kChromium, quote(profile.path()), quote(png), quote("file://" + page.string())));
  EXPECT_EQ(shot.exit_code, 0) << shot.err;
  TempDir work;
  write_text(work / "measure.py",
             "import sys\nimport matplotlib\nmatplotlib.use('Agg')\nimport matplotlib.image as im\nimport numpy as np\n"
             "a = im.imread(sys.argv[1])[..., :3]\n"
             "q = (a * 255).round().astype(np.uint32)\n"
             "distinct = len(np.unique((q[..., 0] << 16) | (q[..., 1] << 8) | q[..., 2]))\n"
             "colourful = float(((a.max(axis=2) - a.min(axis=2)) > 0.1).mean())\n"
             "print(a.shape[1], a.shape[0], distinct, colourful)\n");
  const CliResult m = run_command(fmt::format("{} {} {}", kPython, quote(work / "measure.py"), quote(png)));
  EXPECT_EQ(m.exit_code, 0) << m.err;
  Screenshot s;
  std::istringstream(m.out) >> s.width >> s.height >> s.distinct >> s.colourful;
  return s;
}

TEST_F(ReportCommand, HeadlessChromiumRendersThePageWithItsImages) {
  ASSERT_EQ(result().exit_code, 0) << result().err;
  ASSERT_TRUE(fs::exists(kChromium)) << kChromium << " is missing: run scripts/setup.sh (Debian package chromium)";
  TempDir shots;
  const Screenshot page = take_screenshot(report() / "index.html", shots / "page.png");
  EXPECT_EQ(page.width, 1200);
  EXPECT_EQ(page.height, 2000);
  // The same page without its figures (a copy in a directory without figures/): the
  // check below must tell the two apart, or it would not show that the images render.
  fs::copy_file(report() / "index.html", shots / "index.html");
  const Screenshot bare = take_screenshot(shots / "index.html", shots / "bare.png");
  EXPECT_GT(page.distinct, 500) << "the screenshot is (nearly) blank";
  EXPECT_GT(page.colourful, 0.01) << "the figures do not show";
  EXPECT_GT(page.colourful, 20 * bare.colourful) << "with images " << page.colourful << ", without " << bare.colourful;
}

TEST_F(ReportCommand, FipIsLeftOutAboveTheUserLimitAndThePageSaysSo) {
  TempDir dir;
  const CliResult r = run_smg("report " + quote(source_path("scenarios/example2_50_users.toml")) + " --out " +
                              quote(dir / "r") + " --fip-max-users 49 --quiet");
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
    cells[5] = "abc";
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
      {"missing column",
       "solve/demands.csv",
       "user,theta,value\n1,1.0,0.5\n",
       "--solve {}/solve --figures theta_demand",
       {"solve/demands.csv: has no column t1_omega0"}},
      {"missing demands.csv",
       "solve/demands.csv",
       "",
       "--solve {}/solve --figures theta_demand",
       {"solve/demands.csv: is missing"}},
      {"no per-user dV",
       "fip/fip_trace.csv",
       no_dv,
       "--fip {}/fip",
       {"fip/fip_trace.csv: has no per-user columns dv_1..dv_n"}},
      {"grid with a hole", "price/grid.csv", short_grid, "--price {}/price", {"price/grid.csv: is not a full grid"}},
      {"invalid JSON", "price/price.json", "{\"best\": ", "--price {}/price", {"price/price.json: is not valid JSON"}},
      {"JSON without best", "price/price.json", "{}", "--price {}/price", {"price/price.json: has no key \"best\""}},
  };
  for (const Case& c : cases) {
    TempDir copy;
    for (const char* sub : {"solve", "fip", "price"}) fs::copy(report() / sub, copy / sub, fs::copy_options::recursive);
    fs::copy(learned / "learn", copy / "learn", fs::copy_options::recursive);
    if (c.content.empty())
      fs::remove(copy / c.file);
    else
      write_text(copy / c.file, c.content);
    std::string args = c.args;
    for (std::size_t at; (at = args.find("{}")) != std::string::npos;) args.replace(at, 2, quote(copy.path()));
    const CliResult r = plot("--out " + quote(copy / "figures") + " " + args);
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err;
    for (const std::string& m : c.message) {
      EXPECT_NE(r.err.find(copy.path().string() + "/" + m), std::string::npos) << c.name << ": " << r.err;
    }
    EXPECT_EQ(r.err.find("Traceback"), std::string::npos) << c.name << ": " << r.err;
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

// smg report on the storage scenarios: Example 3 (storage, linear utility: G2 on the lifted
// game and FP + MDP) and Example 5 (a utility table: FP + MDP only, G2 left out).
class ReportLearning : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>();
    example2_ = std::make_unique<CliResult>(run_smg("report " + quote(source_path("scenarios/example3_3_users.toml")) +
                                                    " --out " + quote(dir_->path() / "r2") + " --seed 3 --quiet"));
    example3_ = std::make_unique<CliResult>(run_smg("report " + quote(source_path("scenarios/example5_2_users.toml")) +
                                                    " --out " + quote(dir_->path() / "r3") + " --quiet"));
  }
  static void TearDownTestSuite() {
    example2_.reset();
    example3_.reset();
    dir_.reset();
  }
  static fs::path dir() { return dir_->path(); }
  static const CliResult& example2() { return *example2_; }
  static const CliResult& example3() { return *example3_; }

 private:
  static std::unique_ptr<TempDir> dir_;
  static std::unique_ptr<CliResult> example2_, example3_;
};

std::unique_ptr<TempDir> ReportLearning::dir_;
std::unique_ptr<CliResult> ReportLearning::example2_;
std::unique_ptr<CliResult> ReportLearning::example3_;

// Examples 3 and 5 have storage: the storage-profile figure and its file too.
const std::vector<std::string> kLearningFigures = {"figures/nashconv.png", "figures/action_probabilities.png",
                                                   "figures/storage_profile.png"};
const std::vector<std::string> kLearningFiles = {
    "learn/learn.json", "learn/nashconv.csv", "learn/classes.csv",        "learn/action_probabilities.csv",
    "learn/policy.csv", "learn/policy.json",  "learn/storage_profile.csv"};

void expect_learning_report(const fs::path& report) {
  for (const std::string& f : kLearningFiles) EXPECT_TRUE(fs::is_regular_file(report / f)) << f;
  for (const std::string& f : kLearningFigures) {
    const PngSize s = png_size(report / f);
    ASSERT_TRUE(s.valid) << f << " is not a complete PNG";
    EXPECT_GE(s.width, 500u) << f;
    EXPECT_LE(s.width, 2000u) << f;
    EXPECT_GE(s.height, 350u) << f;
    EXPECT_LE(s.height, 2000u) << f;
    EXPECT_GT(fs::file_size(report / f), 10'000u) << f << " is too small to hold a drawn figure";
  }
  const std::string html = read_text(report / "index.html");
  const std::vector<std::string> refs = references(html);
  const std::set<std::string> seen(refs.begin(), refs.end());
  for (const std::string& r : refs) EXPECT_TRUE(fs::is_regular_file(report / r)) << r << " does not exist";
  for (const std::string& f : kLearningFigures) EXPECT_TRUE(seen.count(f)) << f << " is not shown on the page";
  for (const std::string& f : kLearningFiles) EXPECT_TRUE(seen.count(f)) << f << " is not listed on the page";
  // The final NashConv on the page is the last row of learn/nashconv.csv.
  const auto trace = read_csv(report / "learn/nashconv.csv");
  ASSERT_GE(trace.size(), 3u);
  EXPECT_EQ(trace.front(),
            (std::vector<std::string>{"iteration", "nashconv_sum_over_users", "nashconv_mean_per_user", "method"}));
  EXPECT_EQ(trace.back()[0], "1000");  // the default --learn-iterations
  const double sum = std::stod(trace.back()[1]), mean = std::stod(trace.back()[2]);
  const std::string final_row = fmt::format(
      "<tr><th>final NashConv (iteration 1000): per user / summed over users</th><td>{:.6g} / {:.6g}</td></tr>", mean,
      sum);
  EXPECT_NE(html.find(final_row), std::string::npos) << final_row;
  EXPECT_NE(html.find("<td>" + trace.back()[3] + "</td>"), std::string::npos) << trace.back()[3];
  EXPECT_NE(
      html.find(fmt::format("final NashConv {:.6g} per user ({:.6g} summed over users) at iteration 1000", mean, sum)),
      std::string::npos);
  // No "left out" note about learning any more.
  EXPECT_EQ(html.find("learning panels"), std::string::npos);
}

TEST_F(ReportLearning, Example2HasTheLearningFiguresAndTheDemandGame) {
  ASSERT_EQ(example2().exit_code, 0) << example2().err;
  EXPECT_EQ(example2().err, "");
  expect_learning_report(dir() / "r2");
  for (const char* f : {"solve/summary.json", "fip/fip_trace.csv", "figures/stages.png", "figures/fip_convergence.png"})
    EXPECT_TRUE(fs::is_regular_file(dir() / "r2" / f)) << f;  // G2 applies to the lifted game
  for (const auto& entry : fs::recursive_directory_iterator(dir() / "r2"))
    EXPECT_NE(entry.path().filename().string().front(), '.') << entry.path();
}

TEST_F(ReportLearning, Example2LearnsExactlyAsSmgLearn) {
  ASSERT_EQ(example2().exit_code, 0) << example2().err;
  TempDir learn;
  const CliResult r = run_smg("learn " + quote(source_path("scenarios/example3_3_users.toml")) +
                              " --iterations 1000 --seed 3 --out " + quote(learn / "l") + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const std::string& f : kLearningFiles) {
    const std::string name = fs::path(f).filename().string();
    EXPECT_EQ(read_text(dir() / "r2" / f), read_text(learn / "l" / name)) << f << " differs from smg learn's";
  }
}

TEST_F(ReportLearning, Example3WithAUtilityTableLeavesOutTheDemandGame) {
  ASSERT_EQ(example3().exit_code, 0) << example3().err;
  EXPECT_EQ(example3().err, "");
  expect_learning_report(dir() / "r3");
  for (const char* sub : {"solve", "fip", "price"}) EXPECT_FALSE(fs::exists(dir() / "r3" / sub)) << sub;
  for (const char* f : {"stages", "renewables", "theta_demand", "fip_convergence", "leader_payoff"})
    EXPECT_FALSE(fs::exists(dir() / "r3/figures" / (std::string(f) + ".png"))) << f;
  const std::string html = read_text(dir() / "r3/index.html");
  EXPECT_NE(html.find("The demand game G2 is left out"), std::string::npos);
  EXPECT_NE(html.find("utility table"), std::string::npos);
  EXPECT_EQ(html.find("Key numbers"), std::string::npos);
  EXPECT_EQ(html.find("Equilibrium per stage game"), std::string::npos);
}

TEST_F(ReportLearning, ReportsAreByteReproducible) {
  ASSERT_EQ(example3().exit_code, 0) << example3().err;
  TempDir again;
  const CliResult r = run_smg("report " + quote(source_path("scenarios/example5_2_users.toml")) + " --out " +
                              quote(again / "r3") + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"index.html", "learn/nashconv.csv", "learn/action_probabilities.csv", "learn/learn.json"})
    EXPECT_EQ(read_text(again / "r3" / f), read_text(dir() / "r3" / f)) << f;
}

TEST_F(ReportLearning, BadLearnIterationsWriteNothing) {
  TempDir d;
  const CliResult r = run_smg("report " + quote(source_path("scenarios/example5_2_users.toml")) + " --out " +
                              quote(d / "r") + " --learn-iterations 0");
  EXPECT_EQ(r.exit_code, 2);  // bad usage
  EXPECT_NE(r.err.find("--learn-iterations: value 0 is not allowed, must be ≥ 1"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "r"));
}

}  // namespace
}  // namespace smg::testing
