#include "smg/results/run_journal.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "cli_runner.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/results/metadata.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(RunJournal, LiesBesideTheOutputFolder) {
  EXPECT_EQ(journal_path("out"), std::filesystem::path("out.smg-journal"));
  EXPECT_EQ(journal_path("results/out/"), std::filesystem::path("results/out.smg-journal"));
  EXPECT_EQ(journal_path("/tmp/a/./b"), std::filesystem::path("/tmp/a/b.smg-journal"));
}

// The first line names the command (price's unchanged since its first journals), the second the
// run; the state comes back byte for byte, newlines and zeros included.
TEST(RunJournal, KeepsItsCommandItsRunAndItsStateByteForByte) {
  testing::TempDir tmp;
  const std::vector<std::byte> state{std::byte{0}, std::byte{'\n'}, std::byte{0xff}, std::byte{'\r'}, std::byte{7}};
  write_run_journal(tmp / "p.smg-journal", "price", R"({"a":1})", state);
  EXPECT_EQ(read_bytes(tmp / "p.smg-journal").substr(0, 28), "smg price journal 1\n{\"a\":1}\n");
  EXPECT_EQ(read_run_journal(tmp / "p.smg-journal", "price", R"({"a":1})"), state);
  write_run_journal(tmp / "l.smg-journal", "learn", R"({"a":1})", {});
  EXPECT_EQ(read_bytes(tmp / "l.smg-journal"), "smg learn journal 1\n{\"a\":1}\n");
  EXPECT_TRUE(read_run_journal(tmp / "l.smg-journal", "learn", R"({"a":1})").empty());
  EXPECT_NE(error_of([&] {
              read_run_journal(tmp / "p.smg-journal", "learn", R"({"a":1})");
            }).find("is not a journal of smg learn (its first line should be 'smg learn journal 1')"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              read_run_journal(tmp / "none.smg-journal", "learn", "{}");
            }).find("there is no journal to resume"),
            std::string::npos);
}

// Another run is refused naming the first thing that differs: the scenario and the version
// first, then the options in name order, nested ones by their path.
TEST(RunJournal, RefusesAnotherRunSayingWhatDiffers) {
  testing::TempDir tmp;
  const auto path = tmp / "j.smg-journal";
  const std::string saved = R"({"scenario_sha256":"aa","smg_version":"1","learning":{"iterations":40},"seed":"1"})";
  write_run_journal(path, "learn", saved, {});
  const auto refusal = [&](const std::string& run) { return error_of([&] { read_run_journal(path, "learn", run); }); };
  EXPECT_NE(refusal(R"({"scenario_sha256":"bb","smg_version":"2","learning":{"iterations":40},"seed":"2"})")
                .find(R"(belongs to another run (scenario_sha256 "aa" (this run: "bb")))"),
            std::string::npos);
  EXPECT_NE(refusal(R"({"scenario_sha256":"aa","smg_version":"1","learning":{"iterations":41},"seed":"2"})")
                .find(R"(belongs to another run (learning.iterations 40 (this run: 41)))"),
            std::string::npos);
  EXPECT_NE(refusal(R"({"scenario_sha256":"aa","smg_version":"1","learning":{"iterations":40}})")
                .find(R"(belongs to another run (seed "1" (this run: "none")))"),
            std::string::npos);
}

// learn's run names every option of smg learn and the scenario: a seed or an algorithm apart is
// another run.
TEST(RunJournal, LearnsRunNamesEveryOptionAndTheScenario) {
  const Scenario scenario = load_scenario(testing::source_path("scenarios/example3_3_users.toml"));
  app::LearnSettings settings;
  const Json run = Json::parse(learn_journal_run(scenario, settings));
  for (const auto& record : app::learn_options().records()) EXPECT_TRUE(run.contains(record.name)) << record.name;
  EXPECT_EQ(run["scenario_sha256"], scenario.source_sha256);
  EXPECT_EQ(run["track_users"], "auto");
  app::LearnSettings seeded = settings;
  seeded.seed = 5;
  EXPECT_NE(learn_journal_run(scenario, seeded), learn_journal_run(scenario, settings));
  app::LearnSettings omd = settings;
  omd.algorithm = "omd";
  EXPECT_NE(learn_journal_run(scenario, omd), learn_journal_run(scenario, settings));
}

}  // namespace
}  // namespace smg
