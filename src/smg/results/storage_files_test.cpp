#include "smg/results/storage_files.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_runner.hpp"
#include "heap_watch.hpp"
#include "smg/app/evaluate.hpp"
#include "smg/app/learn.hpp"
#include "smg/results/metadata.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/util/error.hpp"
#include "threaded_processes.hpp"

namespace smg {
namespace {

class PolicyFile : public ::testing::Test {
 protected:
  const Scenario scenario = load_scenario(testing::source_path("scenarios/example3_3_users.toml"));
  const StorageGame game{scenario};

  std::string message_of(const std::string& text) const {
    try {
      parse_policy(text, "p.json", game);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  Json uniform() const { return policy_json(game, Policy::uniform(game), nullptr); }
};

TEST_F(PolicyFile, AWrittenPolicyReadsBack) {
  const Policy p = parse_policy(uniform().dump(), "p.json", game);
  EXPECT_EQ(p.probability, Policy::uniform(game).probability);
}

// nlohmann's own words ("[json.exception.type_error.302] type must be string, but is
// number") named neither the file nor the key.
TEST_F(PolicyFile, AWrongFieldTypeNamesTheFileAndTheKey) {
  EXPECT_EQ(message_of(R"({"format": 1, "version": 1})"), "p.json: format: is an integer, must be a string");
  EXPECT_EQ(message_of(R"([1, 2])"), "p.json: is an array, must be an object {\"format\": \"smg-policy\", ...}");
  Json doc = uniform();
  doc["version"] = "1";
  EXPECT_EQ(message_of(doc.dump()), "p.json: version: is a string, must be an integer");
  doc = uniform();
  doc["policy"][0]["states"][0]["t"] = 1.5;
  EXPECT_EQ(message_of(doc.dump()), "p.json: policy[0].states[0].t: is a number, must be an integer");
  doc = uniform();
  doc["policy"][0]["states"][0]["actions"][0]["p"] = "0.5";
  EXPECT_EQ(message_of(doc.dump()),
            "p.json: policy[0].states[0].actions[0].p: is a string, must be a finite "
            "probability ≥ 0");
  doc = uniform();
  doc["policy"][0]["states"][0]["actions"][0]["d"] = std::uint64_t{18446744073709551615u};
  EXPECT_EQ(message_of(doc.dump()),
            "p.json: policy[0].states[0].actions[0].d: value 18446744073709551615 is out "
            "of range");
  // d = 2^32 + d0 must not wrap to d0 when narrowed to int32.
  doc = uniform();
  Json& action = doc["policy"][0]["states"][0]["actions"][0];
  action["d"] = action["d"].get<std::int64_t>() + (std::int64_t{1} << 32);
  EXPECT_NE(message_of(doc.dump()).find("is not feasible at b = 0 for class 1"), std::string::npos);
}

// A policy nesting arrays tens of thousands deep (120 KB) ended in a segmentation fault.
TEST_F(PolicyFile, DeepNestingIsRefusedWhileParsing) {
  const std::string deep = std::string(60000, '[') + std::string(60000, ']');
  EXPECT_EQ(message_of(deep),
            "p.json:1:17: arrays and objects nest more than 16 deep, more than a policy file has (5)");
  EXPECT_EQ(message_of("{\"format\": \"smg-policy\", \"[[[[\": 1,\n\"levels\": " + deep + "}"),
            "p.json:2:26: arrays and objects nest more than 16 deep, more than a policy file has (5)");
}

// fuzz_policy: a number beyond the range of a double (nlohmann's out_of_range.406, not a
// parse_error) escaped the reader as an uncaught exception. The line and column are those of
// the literal as a number, not of the same text inside a string or a longer number before it.
TEST_F(PolicyFile, ANumberBeyondTheRangeOfADoubleNamesTheLineAndColumn) {
  const std::string small = "0." + std::string(700, '0') + "1e999";  // 1e298, within range
  EXPECT_EQ(message_of("{\"format\": \"smg-policy\", \"note\": \"1e999\", \"x\": " + small + ",\n \"version\": 1e999}"),
            "p.json:2:13: the number 1e999 is beyond the range of a double (magnitude at most about 1.8e308)");
  Json doc = uniform();
  doc["policy"][0]["states"][0]["actions"][0]["p"] = 0.25;
  std::string text = doc.dump();
  text.replace(text.find("0.25"), 4, "-0.5178E71428571428");
  EXPECT_EQ(message_of(text).substr(0, 7), "p.json:");
  EXPECT_NE(message_of(text).find(": the number -0.5178E71428571428 is beyond the range of a double"),
            std::string::npos);
}

TEST_F(PolicyFile, InvalidJsonNamesTheLineAndColumn) {
  EXPECT_EQ(message_of("{\n  \"format\": \"smg-policy\",\n  oops\n}"),
            "p.json:3:3: not valid JSON: syntax error while parsing object key - invalid literal; last read: "
            "'\"smg-policy\",<U+000A>  o'; expected string literal");
}

TEST_F(PolicyFile, AMissingFileIsNamed) {
  try {
    read_policy_file("/nonexistent/policy.json", game);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "/nonexistent/policy.json: cannot open the policy file (No such file or directory)");
  }
}

// learn's and evaluate's JSON and policy.json are streamed (JsonWriter): the bytes of the
// documents built in memory, dumped as before, on an exact tree evaluation (Example 3) and
// on Monte Carlo with utility tables (Example 5: standard errors, sampling, NashConv).
TEST(StorageDocuments, StreamedBytesEqualTheDocumentsBuiltInMemory) {
  for (const char* file : {"scenarios/example3_3_users.toml", "scenarios/example5_2_users.toml"}) {
    const Scenario scenario = load_scenario(testing::source_path(file));
    app::LearnSettings settings;
    settings.iterations = 30;
    const bool monte_carlo = std::string(file).find("example5") != std::string::npos;
    if (monte_carlo) {
      settings.node_limit = 2;
      settings.samples = 16;
    }
    const app::LearnResult r = app::learn(scenario, settings);
    ASSERT_EQ(r.evaluation.exact, !monte_carlo) << file;
    const Json metadata = learn_metadata(scenario, r);
    std::ostringstream learn, policy;
    write_learning_json(learn, scenario, r.game, r.learning, r.evaluation, metadata);
    EXPECT_EQ(learn.str(), learning_json(scenario, r.game, r.learning, r.evaluation, metadata).dump(2) + "\n") << file;
    write_policy_json(policy, r.game, r.learning.policy, metadata);
    EXPECT_EQ(policy.str(), policy_json(r.game, r.learning.policy, metadata).dump(1) + "\n") << file;

    app::EvaluateSettings evaluate;
    if (monte_carlo) evaluate.samples = 16, evaluate.node_limit = 2, evaluate.nashconv = "markov";
    const app::EvaluateResult e = app::evaluate(r.game, r.learning.policy, evaluate);
    ASSERT_TRUE(e.nashconv) << file;
    for (const std::optional<NashConvResult>& nc : {e.nashconv, std::optional<NashConvResult>()}) {
      std::ostringstream out;
      write_evaluate_json(out, scenario, r.game, e.evaluation, nc, metadata);
      EXPECT_EQ(out.str(), evaluate_json(scenario, r.game, e.evaluation, nc, metadata).dump(2) + "\n") << file;
    }
  }
}

// 29 classes in two groups, one with batteries (storage_profile.csv), on a chain whose path tree
// has more than 4 nodes (node_limit = 4: the processes of a run then keep only their classes).
Scenario sharded_scenario() {
  return parse_scenario(R"([renewables]
forecast = [4, 7, 5]
levels = [1, 0, -1]
transition = [["1/2", "1/4", "1/4"], ["1/4", "1/2", "1/4"], ["1/3", "1/3", "1/3"]]
[pricing]
alpha = 1
beta = 1
gamma1 = 1
gamma2 = 1
[[users]]
count = 17
theta = { distribution = "uniform", low = 0.8, high = 1.2, seed = 7 }
dmax = 2
bmax = 2
cmax = 3
[[users]]
count = 12
theta = { distribution = "uniform", low = 0.5, high = 1.5, seed = 8 }
dmax = 2
cmax = 2
)",
                                           "sharded-files");
}

// learn --out of a run whose processes each hold only their classes (threads as processes): rank
// 0 writes the files of the whole policy as the others send their classes block by block
// (policy_blocks.hpp), byte for byte the run alone's, and the others write nothing. Two groups of
// users, one with batteries (storage_profile.csv); with 5 processes rank 0 holds fewer than the
// table's 10 classes, which it receives for the table.
TEST(StorageDocuments, ProcessesHoldingOnlyTheirClassesWriteTheWholePolicysFiles) {
  const Scenario scenario = sharded_scenario();
  app::LearnSettings settings;
  settings.iterations = 12;
  settings.nashconv = "markov";
  settings.node_limit = 4;  // the path tree has more nodes: processes keep only their classes
  const testing::TempDir dir;
  const auto write = [&](const app::LearnResult& r, const std::filesystem::path& out) {
    write_learning_files(out, scenario, r.game, r.learning, r.evaluation, learn_metadata(scenario, r));
  };
  const app::LearnResult alone = app::learn(scenario, settings);
  ASSERT_EQ(alone.game.classes(), 29u);
  ASSERT_TRUE(has_storage_profile(alone.game));
  write(alone, dir / "alone");
  for (const int R : {2, 3, 5}) {
    const std::filesystem::path out = dir / ("np" + std::to_string(R));
    testing::run_as_processes(R, [&](int r) {
      const app::LearnResult part = app::learn(scenario, settings);
      EXPECT_TRUE(part.learning.sharded);
      if (r == 0)
        write(part, out);
      else  // the others call it too (collective) and write nothing
        write_learning_files(out, scenario, part.game, part.learning, part.evaluation, Json());
      if (r == 0) {  // the table prints the first 10 classes' policy
        std::ostringstream table, whole;
        write_learning_table(table, scenario, part.game, part.learning, part.evaluation);
        write_learning_table(whole, scenario, alone.game, alone.learning, alone.evaluation);
        EXPECT_EQ(table.str(), whole.str()) << R << " processes";
      }
    });
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(dir / "alone"))
      names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    for (const std::string& name : names)
      EXPECT_EQ(testing::read_text(out / name), testing::read_text(dir / "alone" / name)) << name << ", " << R;
    std::size_t written = 0;
    for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(out)) ++written;
    EXPECT_EQ(written, names.size());
  }
}

// smg evaluate under mpirun (threads as processes): each process reads only its classes of the
// policy file and evaluates its window (Monte Carlo and the Markov NashConv here); the JSON
// is the run alone's, byte for byte, also with the information-relaxation bound (each process
// its classes' bounds along the same paths).
TEST(StorageDocuments, ProcessesEvaluatingOnlyTheirClassesGiveTheRunAlonesJson) {
  const Scenario scenario = sharded_scenario();
  const StorageGame game(scenario);
  const testing::TempDir dir;
  const Policy learned = app::learn(scenario, [] {
                           app::LearnSettings s;
                           s.iterations = 10;
                           s.nashconv = "none";
                           return s;
                         }()).learning.policy;
  {
    std::ofstream out(dir / "policy.json", std::ios::binary);
    write_policy_json(out, game, learned, nullptr);
  }
  for (const bool bound : {false, true}) {
    app::EvaluateSettings settings;
    settings.node_limit = 4;
    settings.samples = 96;
    settings.nashconv = "markov";
    if (bound) settings.bound = "information-relaxation", settings.bound_samples = 8;
    const auto json = [&](const app::EvaluateResult& r) {
      std::ostringstream out;
      write_evaluate_json(out, scenario, game, r.evaluation, r.nashconv, nullptr, r.bound);
      return out.str();
    };
    const app::EvaluationClasses whole = app::evaluation_classes(game, settings);
    EXPECT_FALSE(whole.sharded);
    const std::string alone =
        json(app::evaluate(game, read_policy_file(dir / "policy.json", game), settings));
    for (const int R : {2, 3}) {
      std::vector<std::string> out(static_cast<std::size_t>(R));
      const ClassShards shards = shard_classes(game, R);
      testing::run_as_processes(R, [&](int r) {
        const app::EvaluationClasses classes = app::evaluation_classes(game, settings);
        EXPECT_TRUE(classes.sharded);
        EXPECT_EQ(classes.first, shards.first(r));
        EXPECT_EQ(classes.last, shards.last(r));
        const Policy part = read_policy_file(dir / "policy.json", game, classes.first, classes.last);
        EXPECT_EQ(part.probability.size(), game.probabilities_of(classes.first, classes.last));
        out[static_cast<std::size_t>(r)] = json(app::evaluate(game, part, settings));
      });
      for (int r = 0; r < R; ++r) EXPECT_EQ(out[static_cast<std::size_t>(r)], alone) << R << " processes, bound " << bound;
    }
  }
}

#ifdef __GLIBC__
using testing::HeapWatch;

// policy.json of 20 classes × 24 stages × 3 levels × 5 storage levels with every action
// (the uniform policy): about 8 MB of JSON, several times that as a Json in memory. The
// streamed writer's heap does not grow with it; the in-memory build's does (the check can fail).
TEST(StorageDocuments, ThePolicyIsStreamedWithoutBuildingItInMemory) {
  std::string forecast;
  for (int t = 0; t < 24; ++t) forecast += (t ? ", " : "") + std::to_string(60 + 20 * (t % 5));
  const Scenario scenario = parse_scenario(R"([renewables]
forecast = [)" + forecast + R"(]
levels = [6, 0, -6]
transition = [["5/11", "5/11", "1/11"], ["1/4", "7/16", "5/16"], ["2/9", "4/9", "1/3"]]
[pricing]
alpha = 10
beta = 12
gamma1 = 1
gamma2 = 1
[[users]]
count = 20
theta = { distribution = "uniform", low = 0.8, high = 1.2, seed = 7 }
dmax = 4
bmax = 4
cmax = 8
)",
                                           "policy-20-classes");
  const StorageGame game(scenario);
  ASSERT_EQ(game.classes(), 20u);
  const Policy policy = Policy::uniform(game);
  HeapWatch streamed;
  {
    std::ostream out(&streamed);
    write_policy_json(out, game, policy, nullptr);
  }
  EXPECT_GT(streamed.written(), std::size_t{4} << 20);
  EXPECT_LT(streamed.growth(), std::size_t{1} << 20) << "written " << streamed.written();
  HeapWatch built;
  {
    std::ostream out(&built);
    out << policy_json(game, policy, nullptr).dump(1) << '\n';
  }
  EXPECT_EQ(built.written(), streamed.written());
  EXPECT_GT(built.growth(), built.written());
}
#endif

}  // namespace
}  // namespace smg
