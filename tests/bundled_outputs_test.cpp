// smg solve and smg price write the same bytes as the smg of main before the demand-game
// solver's rewrite for speed (issue 13), on every bundled scenario: stdout and every
// --out file of each command in tests/reference/bundled_outputs.txt, against the SHA-256
// manifest that tests/reference/make_bundled_outputs.sh made from that build. Since then only
// files that carry the scenario's metadata changed, by design: when the PVDAQ scenarios got
// their [units] (issue 24), the JSON results and JSON stdout of those commands (units, the
// scenario's SHA-256) were re-hashed; their CSV and .npy files kept the reference's bytes. When
// every grid point of G2 came to carry its NE gap (issue 24), the price commands' grid.csv,
// price.json and JSON stdout were re-hashed: with that column emptied (and the key dropped from
// price.json's grid) on every point but the best, each hashes to its earlier entry.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <ostream>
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

struct Command {
  std::string id, args;
};
void PrintTo(const Command& c, std::ostream* os) { *os << c.id; }

std::vector<Command> commands() {
  std::vector<Command> out;
  std::istringstream in(read_text(source_path("tests/reference/bundled_outputs.txt")));
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const std::size_t space = line.find(' ');
    out.push_back({line.substr(0, space), line.substr(space + 1)});
  }
  return out;
}

// path (relative to the command's directory) → SHA-256, for one command id.
std::map<std::string, std::string> expected_hashes(const std::string& id) {
  std::map<std::string, std::string> out;
  std::istringstream in(read_text(source_path("tests/reference/bundled_outputs.sha256")));
  for (std::string hash, path; in >> hash >> path;)
    if (path.rfind(id + "/", 0) == 0) out[path.substr(id.size() + 1)] = hash;
  return out;
}

std::string sha256(const std::filesystem::path& file) {
  const testing::CliResult r = run_command("sha256sum '" + file.string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.out.substr(0, r.out.find(' '));
}

class BundledOutputs : public ::testing::TestWithParam<Command> {};

TEST_P(BundledOutputs, AreTheBytesOfTheReferenceBuild) {
  const Command& c = GetParam();
  const std::map<std::string, std::string> expected = expected_hashes(c.id);
  ASSERT_FALSE(expected.empty()) << "no reference for " << c.id;
  TempDir dir;
  std::string args = c.args;
  if (const std::size_t at = args.find("{dir}"); at != std::string::npos)
    args.replace(at, 5, "'" + (dir / "out").string() + "'");
  // Scenario paths are relative to the repository root, as in the manifest's commands.
  const testing::CliResult r = run_command("cd '" + source_path("") + "' && '" + SMG_BINARY + "' " + args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  testing::write_text(dir / "stdout", r.out);
  std::map<std::string, std::string> actual;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir.path()))
    // The manifest of each --out folder (.smg-output, results/atomic_file.hpp) is newer than
    // the reference build; what it lists is checked here file by file.
    if (entry.is_regular_file() && entry.path().filename() != ".smg-output")
      actual[std::filesystem::relative(entry.path(), dir.path()).string()] = sha256(entry.path());
  EXPECT_EQ(actual, expected) << "smg " << c.args;
}

INSTANTIATE_TEST_SUITE_P(Scenarios, BundledOutputs, ::testing::ValuesIn(commands()),
                         [](const ::testing::TestParamInfo<Command>& info) {
                           std::string name = info.param.id;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

}  // namespace
}  // namespace smg
