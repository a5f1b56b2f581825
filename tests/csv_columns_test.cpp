// The CSV files read into pandas (or any reader that guesses a column's type from its cells)
// as what they are (issue 24): a real-number column is written with a decimal point in every
// cell, so that it never reads as integers because its values happen to be whole (stages.csv,
// demands.csv's omega); an integer column has no empty cells, which would make it real
// (fip_trace.csv's updated_user: 0 on the converged iteration); a number column holds numbers
// only (classes.csv's theta: empty for a utility table, which its `utility` column names).
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "cli_runner.hpp"

namespace smg {
namespace {

using testing::read_text;
using testing::run_command;
using testing::source_path;
using testing::TempDir;

using Table = std::vector<std::vector<std::string>>;  // the header, then the rows

Table read_csv(const std::filesystem::path& path) {
  Table out;
  std::istringstream in(read_text(path));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    out.push_back(cells);
  }
  return out;
}

std::vector<std::string> column(const Table& t, const std::string& name) {
  std::size_t k = 0;
  while (k < t[0].size() && t[0][k] != name) ++k;
  EXPECT_LT(k, t[0].size()) << "no column " << name;
  std::vector<std::string> out;
  for (std::size_t r = 1; r < t.size(); ++r) out.push_back(k < t[r].size() ? t[r][k] : std::string());
  return out;
}

bool is_real(const std::string& s) { return s.find_first_of(".eEn") != std::string::npos; }
bool is_integer(const std::string& s) { return !s.empty() && s.find_first_not_of("-0123456789") == std::string::npos; }

void run(const std::string& args) {
  const testing::CliResult r = run_command("cd '" + source_path("") + "' && '" + SMG_BINARY + "' " + args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

TEST(CsvColumns, RealColumnsOfStagesAndDemandsAlwaysHaveADecimalPoint) {
  TempDir dir;
  run("solve scenarios/example2_50_users.toml --solver fip --out '" + (dir / "out").string() + "'");
  const Table stages = read_csv(dir / "out" / "stages.csv");
  ASSERT_EQ(stages.size(), 1 + 7 * 3u);
  for (const char* name : {"omega", "e", "probability", "total_demand", "price", "controllable", "potential"})
    for (const std::string& cell : column(stages, name)) EXPECT_TRUE(is_real(cell)) << name << ": " << cell;
  for (const char* name : {"t", "level"})
    for (const std::string& cell : column(stages, name)) EXPECT_TRUE(is_integer(cell)) << name << ": " << cell;
  EXPECT_EQ(column(stages, "omega")[0], "20.0");  // whole, yet real
  for (const std::string& cell : column(read_csv(dir / "out" / "demands.csv"), "omega")) EXPECT_TRUE(is_real(cell));
  // FIP's updated user is an integer on every row: 1-based, 0 on the last, converged iteration.
  const std::vector<std::string> updated = column(read_csv(dir / "out" / "fip_trace.csv"), "updated_user");
  ASSERT_FALSE(updated.empty());
  for (const std::string& cell : updated) EXPECT_TRUE(is_integer(cell)) << cell;
  EXPECT_EQ(updated.back(), "0");
  EXPECT_NE(updated.front(), "0");
}

TEST(CsvColumns, ClassesKeepThetaANumberAndNameTheUtilityTable) {
  TempDir dir;
  run("learn scenarios/example5_2_users.toml --iterations 5 --out '" + (dir / "out").string() + "'");
  const Table classes = read_csv(dir / "out" / "classes.csv");
  const std::vector<std::string> theta = column(classes, "theta"), utility = column(classes, "utility");
  ASSERT_EQ(theta.size(), utility.size());
  bool table = false;
  for (std::size_t i = 0; i < theta.size(); ++i) {
    EXPECT_TRUE(utility[i] == "linear" || utility[i] == "table") << utility[i];
    if (utility[i] == "table") {
      table = true;
      EXPECT_EQ(theta[i], "");  // NaN to pandas: the column stays a number column
    } else {
      EXPECT_TRUE(is_real(theta[i])) << theta[i];
    }
  }
  EXPECT_TRUE(table) << "example 5 has users with a utility table";
}

}  // namespace
}  // namespace smg
