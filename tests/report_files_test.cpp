// smg report writes the same result files as the commands it stands for (app/report.hpp):
// solve/ = `smg solve --solver potential --out`, fip/ = `smg solve --solver fip --out`,
// price/ = `smg price --solver potential --out`,
// learn/ = `smg learn --iterations K --bound information-relaxation --out` (the report shows the bound),
// byte for byte, on every bundled scenario.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli_runner.hpp"
#include "report_checks.hpp"

namespace smg::testing {
namespace {

namespace fs = std::filesystem;

/// Every file of `dir`, relative, sorted.
std::vector<std::string> files_of(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(fs::relative(e.path(), dir).string());
  std::sort(out.begin(), out.end());
  return out;
}

/// The two files have the same bytes (read in blocks: the 10^6-user results are large).
bool same_bytes(const fs::path& a, const fs::path& b) {
  if (fs::file_size(a) != fs::file_size(b)) return false;
  std::ifstream x(a, std::ios::binary), y(b, std::ios::binary);
  std::vector<char> p(1 << 20), q(1 << 20);
  while (x && y) {
    x.read(p.data(), static_cast<std::streamsize>(p.size()));
    y.read(q.data(), static_cast<std::streamsize>(q.size()));
    if (x.gcount() != y.gcount() || !std::equal(p.begin(), p.begin() + x.gcount(), q.begin())) return false;
  }
  return x.eof() && y.eof();
}

/// Compares the two directories file by file, then removes both (so that the disk holds at
/// most one command's result beside the report).
void expect_same_files(const fs::path& report_part, const fs::path& command_out, const std::string& what) {
  ASSERT_TRUE(fs::is_directory(report_part)) << what;
  ASSERT_TRUE(fs::is_directory(command_out)) << what;
  EXPECT_EQ(files_of(report_part), files_of(command_out)) << what;
  for (const std::string& f : files_of(command_out))
    EXPECT_TRUE(same_bytes(report_part / f, command_out / f)) << what << ": " << f << " differs";
  fs::remove_all(report_part);
  fs::remove_all(command_out);
}

/// FP + MDP iterations of the report and of `smg learn` here: the point is the files, not the
/// policy (the report's default of 1000 is in ReportLearning).
const char* const kLearnIterations = "100";

/// Runs the report and the commands on `scenario` and compares what they wrote.
void check_scenario(const std::string& scenario, bool g2, bool fip, bool pricing, bool learn) {
  TempDir dir;
  const std::string file = quote(source_path("scenarios/" + scenario));
  const CliResult report = run_smg("report " + file + " --out " + quote(dir / "r") + " --plotter " +
                                   quote(stub_plotter()) + " --learn-iterations " + kLearnIterations + " --quiet");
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
    ASSERT_EQ(run_smg("learn " + file + " --iterations " + kLearnIterations +
                      " --bound information-relaxation --quiet --out " + quote(dir / "learn"))
                  .exit_code,
              0);
    expect_same_files(dir / "r/learn", dir / "learn", scenario + " learn");
  }
}

// One test per bundled scenario.
TEST(ReportFiles, EqualTheCommandsFilesOnExample2) {
  check_scenario("example2_50_users.toml", true, true, true, false);
}

TEST(ReportFiles, EqualTheCommandsFilesOnExample3WithStorage) {
  check_scenario("example3_3_users.toml", true, true, false, true);  // the lifted NashConv in solve/summary.json
}

TEST(ReportFiles, EqualTheCommandsFilesOnExample5WithAUtilityTable) {
  check_scenario("example5_2_users.toml", false, false, false, true);  // G1 only
}

TEST(ReportFiles, EqualTheCommandsFilesOnPvdaqDaily) {
  check_scenario("pvdaq_daily_50_users.toml", true, true, true, false);
}

// The 10^6-user scenarios (a few seconds each; about a minute of CPU in the sanitizer build).
TEST(ReportFilesLarge, EqualTheCommandsFilesOnTheSyntheticMillionUsers) {
  check_scenario("synthetic_1m.toml", true, false, true, false);
}

TEST(ReportFilesLarge, EqualTheCommandsFilesOnTheMillionPvdaqUsers) {
  check_scenario("pvdaq_hourly_1m_users.toml", true, false, true, false);
}

}  // namespace
}  // namespace smg::testing
