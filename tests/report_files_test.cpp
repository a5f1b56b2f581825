// smg report writes the same result files as the commands it stands for (app/report.hpp):
// solve/ = `smg solve --solver potential --out`, fip/ = `smg solve --solver fip --out`,
// price/ = `smg price --solver potential --out`, learn/ = `smg learn --iterations K --out`,
// byte for byte, on every bundled scenario.
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli_runner.hpp"

namespace smg::testing {
namespace {

namespace fs = std::filesystem;

std::string quote(const fs::path& p) { return "'" + p.string() + "'"; }

/// A plotting script that writes an empty file for every figure and format asked for (the
/// figures are tested elsewhere; here only the result files matter).
void write_stub_plotter(const fs::path& file) {
  write_text(file,
             "import sys, os\n"
             "a = sys.argv[1:]\n"
             "out = a[a.index('--out') + 1]\n"
             "os.makedirs(out, exist_ok=True)\n"
             "for f in a[a.index('--figures') + 1].split(','):\n"
             "    for x in a[a.index('--formats') + 1].split(','):\n"
             "        open(os.path.join(out, f + '.' + x), 'w').close()\n");
}

/// Every file of `dir`, relative, sorted.
std::vector<std::string> files_of(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(fs::relative(e.path(), dir).string());
  std::sort(out.begin(), out.end());
  return out;
}

void expect_same_files(const fs::path& report_part, const fs::path& command_out, const std::string& what) {
  ASSERT_TRUE(fs::is_directory(report_part)) << what;
  ASSERT_TRUE(fs::is_directory(command_out)) << what;
  EXPECT_EQ(files_of(report_part), files_of(command_out)) << what;
  for (const std::string& f : files_of(command_out))
    EXPECT_TRUE(read_text(report_part / f) == read_text(command_out / f)) << what << ": " << f << " differs";
}

/// Runs the report and the commands on `scenario` and compares what they wrote.
void check_scenario(const std::string& scenario, bool g2, bool fip, bool pricing, bool learn) {
  TempDir dir;
  write_stub_plotter(dir / "plot.py");
  const std::string file = quote(source_path("scenarios/" + scenario));
  const CliResult report =
      run_smg("report " + file + " --out " + quote(dir / "r") + " --plotter " + quote(dir / "plot.py") + " --quiet");
  ASSERT_EQ(report.exit_code, 0) << scenario << ": " << report.err;
  EXPECT_EQ(fs::exists(dir / "r/solve"), g2) << scenario;
  if (g2) {
    const CliResult solve = run_smg("solve " + file + " --solver potential --quiet --out " + quote(dir / "solve"));
    ASSERT_EQ(solve.exit_code, 0) << solve.err;
    expect_same_files(dir / "r/solve", dir / "solve", scenario + " solve");
  }
  EXPECT_EQ(fs::exists(dir / "r/fip"), fip) << scenario;
  if (fip) {
    ASSERT_EQ(run_smg("solve " + file + " --solver fip --quiet --out " + quote(dir / "fip")).exit_code, 0);
    expect_same_files(dir / "r/fip", dir / "fip", scenario + " fip");
  }
  EXPECT_EQ(fs::exists(dir / "r/price"), pricing) << scenario;
  if (pricing) {
    ASSERT_EQ(run_smg("price " + file + " --solver potential --quiet --out " + quote(dir / "price")).exit_code, 0);
    expect_same_files(dir / "r/price", dir / "price", scenario + " price");
  }
  EXPECT_EQ(fs::exists(dir / "r/learn"), learn) << scenario;
  if (learn) {
    ASSERT_EQ(run_smg("learn " + file + " --iterations 1000 --quiet --out " + quote(dir / "learn")).exit_code, 0);
    expect_same_files(dir / "r/learn", dir / "learn", scenario + " learn");
  }
}

TEST(ReportFiles, EqualTheCommandsFilesOnTheSmallBundledScenarios) {
  check_scenario("example2_50_users.toml", true, true, true, false);
  // Storage: the lifted NashConv in solve/summary.json.
  check_scenario("example3_3_users.toml", true, true, false, true);
  check_scenario("example5_2_users.toml", false, false, false, true);  // a utility table: G1 only
  check_scenario("pvdaq_daily_50_users.toml", true, true, true, false);
}

// The 10^6-user scenarios (a few seconds each; about a minute of CPU in the sanitizer build).
TEST(ReportFilesLarge, EqualTheCommandsFilesOnTheMillionUserScenarios) {
  check_scenario("synthetic_1m.toml", true, false, true, false);
  check_scenario("pvdaq_hourly_1m_users.toml", true, false, true, false);
}

}  // namespace
}  // namespace smg::testing
