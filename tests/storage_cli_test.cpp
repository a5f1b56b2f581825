// smg learn, smg evaluate and smg solve on storage scenarios, through the binary.
#include <gtest/gtest.h>

#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace smg::testing {
namespace {

using nlohmann::json;

TEST(LearnCli, Example2JsonCarriesNashConvValuesAndItsOptionsNotThePolicy) {
  const CliResult r =
      run_smg("learn '" + source_path("scenarios/example3_3_users.toml") + "' --iterations 100 --format json --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json doc = json::parse(r.out);
  ASSERT_TRUE(doc["nashconv"].is_array());
  ASSERT_EQ(doc["nashconv"].size(), 101u);  // every iteration: the tree has 39 nodes
  EXPECT_EQ(doc["nashconv"][0]["iteration"], 0);
  EXPECT_EQ(doc["nashconv"][100]["iteration"], 100);
  EXPECT_EQ(doc["nashconv"][100]["method"], "history tree (exact)");
  EXPECT_LT(doc["nashconv"][100]["mean_per_user"].get<double>(), doc["nashconv"][1]["mean_per_user"].get<double>());
  // Three distinct users: three classes of one; the sum over users is 3 × the mean per user.
  EXPECT_NEAR(doc["nashconv"][100]["sum_over_users"].get<double>(),
              3 * doc["nashconv"][100]["mean_per_user"].get<double>(), 1e-12);
  EXPECT_EQ(doc["users"], 3);
  EXPECT_EQ(doc["classes"].size(), 3u);
  EXPECT_EQ(doc["classes"][1]["count"], 1);
  EXPECT_EQ(doc["classes"][1]["theta"], 1.0);
  EXPECT_EQ(doc["values"].size(), 3u);
  EXPECT_FALSE(doc.contains("policy")) << "the policy belongs in policy.json";
  EXPECT_EQ(doc["variant"], "sampled");
  // The metadata: version, the scenario file and its SHA-256, the options as resolved.
  const json& meta = doc["metadata"];
  EXPECT_EQ(meta["scenario_file"], source_path("scenarios/example3_3_users.toml"));
  EXPECT_EQ(meta["scenario_sha256"].get<std::string>().size(), 64u);
  EXPECT_TRUE(meta["smg_version"].is_string());
  EXPECT_EQ(meta["options"]["seed"], 1);  // example3_3_users.toml has no [solver] seed: the default
  EXPECT_EQ(meta["options"]["iterations"], 100);
  EXPECT_EQ(meta["options"]["variant"], "sampled");
  EXPECT_EQ(meta["options"]["algorithm"], "fp");
  EXPECT_EQ(meta["options"]["track_users"], "auto");
  EXPECT_EQ(meta["options"]["evaluation"]["monte_carlo_seed"], 1);
  EXPECT_TRUE(meta["units"]["energy"].is_null());
  // The stages of the evaluation name the level and its value ω.
  const json& stage = doc["evaluation"]["stages"][0];
  EXPECT_EQ(stage["level"], 1);
  EXPECT_EQ(stage["omega"], 2);
}

// `smg learn` takes the scenario's [solver] seed as `smg report` does: the same file gives
// the same result, and the seed is recorded.
// --algorithm fp is the default, with the same bytes; another name is refused with the choices.
TEST(LearnCli, TheAlgorithmFlagSelectsTheSolver) {
  const std::string example = "'" + source_path("scenarios/example3_3_users.toml") + "' --iterations 30";
  const CliResult plain = run_smg("learn " + example + " --format json --quiet");
  const CliResult fp = run_smg("learn " + example + " --algorithm fp --format json --quiet");
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  ASSERT_EQ(fp.exit_code, 0) << fp.err;
  EXPECT_EQ(fp.out, plain.out);
  const CliResult other = run_smg("learn " + example + " --algorithm mirror-descent --quiet");
  EXPECT_NE(other.exit_code, 0);
  EXPECT_NE(other.err.find("--algorithm"), std::string::npos) << other.err;
  EXPECT_TRUE(other.out.empty()) << other.out;
}

TEST(LearnCli, HonoursTheScenariosSolverSeed) {
  TempDir dir;
  std::string text = read_text(source_path("scenarios/example3_3_users.toml"));
  write_text(dir / "seeded.toml", text + "\n[solver]\nseed = 7\n");
  auto learn = [&](const std::string& file, const std::string& flags) {
    const CliResult r = run_smg("learn '" + file + "' --iterations 40 --format json --quiet " + flags);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return json::parse(r.out);
  };
  const json scenario_seed = learn((dir / "seeded.toml").string(), "");
  const json flag_seed = learn(source_path("scenarios/example3_3_users.toml"), "--seed 7");
  const json other_seed = learn((dir / "seeded.toml").string(), "--seed 8");
  EXPECT_EQ(scenario_seed["metadata"]["options"]["seed"], 7);
  EXPECT_EQ(other_seed["metadata"]["options"]["seed"], 8);
  EXPECT_EQ(scenario_seed["nashconv"], flag_seed["nashconv"]);
  EXPECT_EQ(scenario_seed["values"], flag_seed["values"]);
  // The seed matters: sampled episodes from seed 8 learn another trajectory.
  EXPECT_NE(scenario_seed["nashconv"], other_seed["nashconv"]);
}

TEST(LearnCli, RefusesNegativeAndOutOfRangeOptionsInsteadOfWrapping) {
  const std::string file = "'" + source_path("scenarios/example3_3_users.toml") + "' --iterations 3 --quiet";
  for (const char* flags : {"--seed -1", "--seed=-1", "--node-limit -5", "--seed 18446744073709551616", "--seed 0x10",
                            "--seed 010", "--iterations 99999999999999999999", "--samples 1.5", "--track-users 0",
                            "--track-users 4", "--track-users 1,1"}) {
    const CliResult r = run_smg("learn " + file + " " + flags);
    EXPECT_EQ(r.exit_code, 2) << flags << ": " << r.err;
    EXPECT_EQ(r.out, "") << flags;
  }
  const CliResult negative = run_smg("learn " + file + " --seed -1");
  EXPECT_NE(negative.err.find("--seed: value -1 is not allowed, must be ≥ 0"), std::string::npos) << negative.err;
  const CliResult huge = run_smg("learn " + file + " --seed 18446744073709551616");
  EXPECT_NE(huge.err.find("--seed: value 18446744073709551616 is out of range, must be in 0..18446744073709551615"),
            std::string::npos)
      << huge.err;
  const CliResult missing = run_smg("learn " + file + " --track-users 4");
  EXPECT_NE(missing.err.find("--track-users: user 4 does not exist; the scenario has 3 users"), std::string::npos)
      << missing.err;
}

TEST(LearnCli, TracksTheGivenUsers) {
  TempDir dir;
  const CliResult r = run_smg("learn '" + source_path("scenarios/example3_3_users.toml") +
                              "' --iterations 5 --quiet --track-users 3,2 --out '" + (dir / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string csv = read_text(dir / "out" / "action_probabilities.csv");
  EXPECT_EQ(csv.find("\n0,1,"), std::string::npos) << "user 1 is not tracked";
  EXPECT_NE(csv.find("\n0,2,"), std::string::npos);
  EXPECT_NE(csv.find("\n0,3,"), std::string::npos);
  const json learned = json::parse(read_text(dir / "out" / "learn.json"));
  EXPECT_EQ(learned["metadata"]["options"]["track_users"], json::array({2, 3}));
}

// The default panels follow the users whose policy changes the most, every storage class
// among them: here the batteries are users 9 and 10, beyond the first eight.
TEST(LearnCli, DefaultTrackingIncludesEveryStorageClass) {
  TempDir dir;
  write_text(dir / "batteries.toml", R"(
[renewables]
forecast = [5, 11, 8]
levels = [2, 0, -2]
transition = [["5/11", "5/11", "1/11"], ["1/4", "7/16", "5/16"], ["2/9", "4/9", "1/3"]]
[pricing]
alpha = 1.5
beta = 1.5
gamma1 = 1
gamma2 = 1
[[users]]
theta = [0.8, 0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.15]
dmax = 4
[[users]]
theta = [0.9, 1.1]
dmax = 4
bmax = 2
cmax = 6
)");
  const CliResult r = run_smg("learn '" + (dir / "batteries.toml").string() + "' --iterations 30 --quiet --out '" +
                              (dir / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::set<int> users;
  std::istringstream csv(read_text(dir / "out" / "action_probabilities.csv"));
  std::string line;
  std::getline(csv, line);
  while (std::getline(csv, line)) users.insert(std::stoi(line.substr(line.find(',') + 1)));
  EXPECT_EQ(users.size(), 4u) << "max(4, classes) users";
  EXPECT_TRUE(users.count(9) || users.count(10)) << "no user with a battery is tracked";
  EXPECT_LT(*users.begin(), 9) << "no user without a battery is tracked";
}

TEST(Logging, ProgressLinesWhenAskedAndNothingWhenQuiet) {
  const std::string file = "'" + source_path("scenarios/example3_3_users.toml") + "' --iterations 50";
  // stderr is not a terminal here: by default nothing, with --progress plain lines.
  EXPECT_EQ(run_smg("learn " + file).err, "");
  const CliResult progress = run_smg("learn " + file + " --progress");
  ASSERT_EQ(progress.exit_code, 0) << progress.err;
  EXPECT_NE(progress.err.find("smg learn: FP+MDP iteration 1/50\n"), std::string::npos) << progress.err;
  // The last line also says the time taken, the rate and what is left (nothing, at the end).
  const std::size_t last = progress.err.find("smg learn: FP+MDP iteration 50/50 (");
  ASSERT_NE(last, std::string::npos) << progress.err;
  const std::string line = progress.err.substr(last, progress.err.find('\n', last) - last);
  EXPECT_NE(line.find(" elapsed, "), std::string::npos) << line;
  EXPECT_NE(line.find(", about 0:00 left)"), std::string::npos) << line;
  EXPECT_EQ(progress.err.find('\r'), std::string::npos) << "a batch log gets lines, not carriage returns";
  const CliResult verbose = run_smg("learn " + file + " --verbose");
  EXPECT_NE(verbose.err.find("FP+MDP: "), std::string::npos) << verbose.err;  // the timing note
  EXPECT_NE(verbose.err.find("options: {"), std::string::npos) << verbose.err;
  EXPECT_EQ(verbose.out, progress.out) << "stdout does not depend on the logging";
  const CliResult quiet = run_smg("learn " + file + " --quiet --progress");
  EXPECT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_EQ(quiet.err, "") << "--quiet silences --progress too";
}

TEST(LearnCli, OutDirectoryRoundTripsThroughEvaluate) {
  TempDir dir;
  const std::string scenario = source_path("scenarios/example3_3_users.toml");
  const CliResult r = run_smg("learn '" + scenario + "' --iterations 30 --variant expected --quiet --out '" +
                              (dir / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f :
       {"learn.json", "policy.json", "nashconv.csv", "classes.csv", "action_probabilities.csv", "policy.csv"})
    EXPECT_TRUE(std::filesystem::exists(dir / "out" / f)) << f;
  EXPECT_EQ(read_text(dir / "out" / "nashconv.csv").substr(0, 65),
            "iteration,nashconv_sum_over_users,nashconv_mean_per_user,method\n0");
  const json learned = json::parse(read_text(dir / "out" / "learn.json"));
  const CliResult e =
      run_smg("evaluate '" + scenario + "' --policy '" + (dir / "out" / "policy.json").string() + "' --format json");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const json evaluated = json::parse(e.out);
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_NEAR(evaluated["values"][i].get<double>(), learned["values"][i].get<double>(), 1e-9);
  EXPECT_NEAR(evaluated["nashconv"]["mean_per_user"].get<double>(),
              learned["nashconv"].back()["mean_per_user"].get<double>(), 1e-9);
  EXPECT_NEAR(evaluated["nashconv"]["sum_over_users"].get<double>(),
              learned["nashconv"].back()["sum_over_users"].get<double>(), 1e-9);
  // Monte Carlo agrees within 4 standard errors.
  const CliResult mc = run_smg("evaluate '" + scenario + "' --policy '" + (dir / "out" / "policy.json").string() +
                               "' --method montecarlo --samples 4000 --nashconv none --format json");
  ASSERT_EQ(mc.exit_code, 0) << mc.err;
  const json m = json::parse(mc.out);
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_LE(std::abs(m["values"][i].get<double>() - evaluated["values"][i].get<double>()),
              4 * m["evaluation"]["value_standard_errors"][i].get<double>());
}

// Beyond the node limit the final evaluation is Monte Carlo with a chosen path count: at most K paths by default
// (the learning's cost), stated in the result; bad sampling options are usage errors naming their flags.
TEST(LearnCli, FinalMonteCarloEvaluationCostsWhatTheLearningDid) {
  const std::string scenario = source_path("scenarios/example3_3_users.toml");
  const CliResult r =
      run_smg("learn '" + scenario + "' --iterations 100 --node-limit 10 --nashconv markov --format json --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json e = json::parse(r.out)["evaluation"];
  EXPECT_EQ(e["method"], "montecarlo");
  EXPECT_EQ(e["sampling"]["rule"], "relative_error");
  EXPECT_EQ(e["sampling"]["relative_error"], 0.001);
  EXPECT_EQ(e["sampling"]["max_samples"], 128);  // K = 100, at least 128
  const auto samples = e["samples"].get<std::int64_t>();
  EXPECT_TRUE(e["sampling"]["reached"].get<bool>() ? samples % 128 == 0 && samples <= 128 : samples == 128) << e;
  const CliResult fixed = run_smg("learn '" + scenario +
                                  "' --iterations 100 --node-limit 10 --nashconv markov --samples 500 --format json "
                                  "--quiet");
  ASSERT_EQ(fixed.exit_code, 0) << fixed.err;
  EXPECT_EQ(json::parse(fixed.out)["evaluation"]["samples"], 500);
  EXPECT_EQ(json::parse(fixed.out)["evaluation"]["sampling"]["rule"], "fixed");
  for (const auto& [flags, flag] :
       {std::pair{"--max-samples 100", "--max-samples"}, std::pair{"--samples 1", "--samples"},
        std::pair{"--relative-error 0", "--relative-error"}, std::pair{"--relative-error 1.5", "--relative-error"}}) {
    const CliResult bad = run_smg("learn '" + scenario + "' --iterations 5 " + flags + " --quiet");
    EXPECT_EQ(bad.exit_code, 2) << flags;
    EXPECT_NE(bad.err.find(flag), std::string::npos) << bad.err;
  }
}

TEST(LearnCli, Example3StoresAtStage1) {
  const CliResult r =
      run_smg("learn '" + source_path("scenarios/example5_2_users.toml") + "' --iterations 200 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("t1 (omega 0, b 0): (3, 2)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(1, 2)"), std::string::npos) << r.out;
}

TEST(SolveCli, StorageScenarioReportsTheLiftedNashConv) {
  const CliResult r = run_smg("solve '" + source_path("scenarios/example3_3_users.toml") + "' --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json doc = json::parse(r.out);
  EXPECT_LE(std::abs(doc["storage_nashconv"]["mean_per_user"].get<double>()), 1e-9);
  EXPECT_GE(doc["storage_nashconv"]["mean_per_user"].get<double>(), 0);  // rounding is reported as 0
  EXPECT_GE(doc["storage_nashconv"]["sum_over_users"].get<double>(), 0);
  EXPECT_EQ(doc["storage_nashconv"]["method"], "markov MDP (exact)");
  const CliResult t = run_smg("solve '" + source_path("scenarios/example3_3_users.toml") + "'");
  EXPECT_NE(t.out.find("NashConv in G1"), std::string::npos);
  const CliResult bad = run_smg("solve '" + source_path("scenarios/example5_2_users.toml") + "'");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("needs linear utility"), std::string::npos) << bad.err;
}

// Bad input: a clear message, exit 1, no output directory and nothing on stdout.
void expect_rejected(const std::string& args, const std::string& message, const TempDir& dir) {
  const CliResult r = run_smg(args + " --out '" + (dir / "out").string() + "'");
  EXPECT_NE(r.exit_code, 0) << args;
  EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "out")) << args;
}

TEST(LearnCli, RejectsBadInputsWithoutOutput) {
  TempDir dir;
  const std::string base = read_text(source_path("scenarios/example5_2_users.toml"));
  auto scenario_with = [&](const std::string& from, const std::string& to, const std::string& name) {
    std::string text = base;
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    write_text(dir / name, text);
    return "learn '" + (dir / name).string() + "' --iterations 5";
  };
  expect_rejected(scenario_with("utility = [0, 0.9, 1.8, 1.8, 1.8]", "utility = [0, 0.9, 1.8]", "short.toml"),
                  "users[0].utility: has 3 values, must have cmax + 1 = 5", dir);
  expect_rejected(scenario_with("utility = [0, 0.9, 1.8, 1.8, 1.8]", "utility = [0, 0.9, inf, 1.8, 1.8]", "inf.toml"),
                  "users[0].utility[2]: value inf is not allowed", dir);
  expect_rejected(scenario_with("initial_storage = 0", "initial_storage = 2", "init.toml"),
                  "users[0].initial_storage: value 2 is outside the storage levels 0..bmax = 0..1", dir);
  expect_rejected(scenario_with("cmax = 4", "cmax = 0", "cmax.toml"), "users[0].cmax: cmax = 0 < dmin = 1", dir);
  expect_rejected("learn '" + source_path("scenarios/example3_3_users.toml") + "' --variant both", "--variant", dir);
  expect_rejected("learn '" + source_path("scenarios/example3_3_users.toml") + "' --iterations 0", "--iterations", dir);
  expect_rejected("learn '" + source_path("scenarios/example3_3_users.toml") + "' --policy-step-exponent 0.4",
                  "--policy-step-exponent", dir);
  expect_rejected("learn '" + source_path("scenarios/example3_3_users.toml") + "' --nashconv tree --node-limit 10",
                  "--node-limit", dir);
}

/// Example 3 without batteries (bmax = 0, C = D) and with Example 4's leader costs: 3 users with 5
/// demands, 125 joint actions per stage game, 9 stage games.
std::string example3_without_batteries(const TempDir& dir) {
  std::string text = read_text(source_path("scenarios/example3_3_users.toml"));
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"bmax = 2 ", "bmax = 0 "}, {"cmax = 6 ", "cmax = 4 "}}) {
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  }
  text += "\n[leader]\nunit_cost = 1\npenalty = 0.1\ntarget = 8\n";
  write_text(dir / "no_batteries.toml", text);
  return "'" + (dir / "no_batteries.toml").string() + "'";
}

TEST(LearnCli, CceBandOfAGameWithoutStorage) {
  TempDir dir;
  const std::string scenario = example3_without_batteries(dir);
  const std::string out = (dir / "band").string();
  const CliResult r =
      run_smg("learn " + scenario + " --iterations 200 --algorithm cce --cce-band true --out '" + out + "' --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json learned = json::parse(read_text(dir / "band" / "learn.json"));
  ASSERT_TRUE(learned.contains("cce_band")) << learned.dump(2);
  const json& band = learned["cce_band"];
  EXPECT_EQ(band["max_joint_actions"], 100000);
  EXPECT_EQ(band["largest_joint_actions"], 125);
  EXPECT_EQ(band["stages"].size(), 9u);
  double lowest = 0, highest = 0, probability = 0;
  for (const json& s : band["stages"]) {
    EXPECT_EQ(s["joint_actions"], 125);
    EXPECT_LE(s["lowest"].get<double>(), s["highest"].get<double>() + 1e-9);
    lowest += s["probability"].get<double>() * s["lowest"].get<double>();
    highest += s["probability"].get<double>() * s["highest"].get<double>();
    probability += s["probability"].get<double>();
  }
  EXPECT_NEAR(probability, 3, 1e-12);  // each of the 3 stages sums to 1
  EXPECT_NEAR(band["lowest"].get<double>(), lowest, 1e-9);
  EXPECT_NEAR(band["highest"].get<double>(), highest, 1e-9);
  const json& under = band["under_the_cce"];
  EXPECT_EQ(under["leader_payoff"], learned["evaluation"]["leader_payoff"]);
  EXPECT_TRUE(under["in_band"].is_boolean());
  EXPECT_EQ(band["pure_nash"]["in_band"], true);  // a pure equilibrium is a CCE of every stage game
  // The table says it in one line; "auto" computes it too; "false" and fp leave it out.
  const CliResult table = run_smg("learn " + scenario + " --iterations 200 --algorithm cce");
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("CCE band of U over the per-stage CCEs: ["), std::string::npos) << table.out;
  const CliResult off = run_smg("learn " + scenario + " --iterations 20 --algorithm cce --cce-band false");
  EXPECT_EQ(off.out.find("CCE band"), std::string::npos) << off.out;
  const CliResult fp = run_smg("learn " + scenario + " --iterations 20");
  EXPECT_EQ(fp.out.find("CCE band"), std::string::npos) << fp.out;
}

TEST(LearnCli, CceBandRefusalsNameTheFlagAndWriteNothing) {
  TempDir dir;
  auto expect_usage_error = [&](const std::string& args, const std::string& message) {
    const CliResult r = run_smg(args + " --out '" + (dir / "out").string() + "'");
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("--cce-band"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(std::filesystem::exists(dir / "out")) << args;
  };
  const std::string no_batteries = example3_without_batteries(dir);
  expect_usage_error("learn " + no_batteries + " --iterations 5 --cce-band true", "needs algorithm = cce");
  expect_usage_error("learn '" + source_path("scenarios/example5_2_users.toml") +
                         "' --iterations 5 --algorithm cce --cce-band true",
                     "has a battery");
  expect_usage_error("learn '" + source_path("scenarios/example2_50_users.toml") +
                         "' --iterations 5 --algorithm cce --cce-band true",
                     "a stage game has 8.88178e+34 joint actions, above the limit 100000");
  // "auto" leaves the band out where it cannot be computed.
  const CliResult big = run_smg("learn '" + source_path("scenarios/example2_50_users.toml") +
                                "' --iterations 5 --algorithm cce --quiet --out '" + (dir / "auto").string() + "'");
  ASSERT_EQ(big.exit_code, 0) << big.err;
  EXPECT_FALSE(json::parse(read_text(dir / "auto" / "learn.json")).contains("cce_band"));
}

TEST(LearnCli, RejectsBadHistogramsWithoutOutput) {
  TempDir dir;
  const std::string base = read_text(source_path("scenarios/example3_3_users.toml"));
  auto scenario_with = [&](const std::string& theta, const std::string& name) {
    std::string text = base;
    const std::string from = "theta = [0.9, 1, 1.1]   # three users";
    EXPECT_NE(text.find(from), std::string::npos);
    text.replace(text.find(from), from.size(), theta);
    write_text(dir / name, text);
    return "learn '" + (dir / name).string() + "' --iterations 5";
  };
  expect_rejected(scenario_with("theta = [0.9, 1.1]\ncounts = [2, 3]\ncount = 4", "sum.toml"),
                  "sum.toml:21: users[0].counts: sum to 5 users but count = 4", dir);
  expect_rejected(scenario_with("theta = [0.9, 1.1]\ncounts = [2, 0]", "zero.toml"),
                  "users[0].counts[1]: value 0 is not allowed: a class of zero users", dir);
  expect_rejected(scenario_with("count = 4\ntheta = { distribution = \"uniform\", low = 1, high = 2, classes = 5 }",
                                "classes.toml"),
                  "users[0].theta.classes: value 5 is more than count = 4", dir);
  // A valid histogram: 7 users in 2 classes, learned per class.
  const CliResult r =
      run_smg(scenario_with("theta = [0.9, 1.1]\ncounts = [3, 4]", "ok.toml") + " --format json --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json doc = json::parse(r.out);
  EXPECT_EQ(doc["users"], 7);
  ASSERT_EQ(doc["classes"].size(), 2u);
  EXPECT_EQ(doc["classes"][0]["count"], 3);
  EXPECT_EQ(doc["classes"][1]["first_user"], 4);
  EXPECT_EQ(doc["values"].size(), 2u);
  EXPECT_FALSE(doc.contains("policy")) << "the policy is in policy.json (--out), not in learn's JSON";
}

// --bound information-relaxation adds "nashconv_bound" beside "nashconv" (and a line to the
// table): on example 2 (27 renewable paths) exact and at least the exact tree NashConv; sampled
// with --bound-samples below 27, with its standard error and seed; the same seed gives the same
// bytes. Without the flag the output has no such field.
TEST(EvaluateCli, InformationRelaxationBoundSitsBesideNashConv) {
  TempDir dir;
  const std::string scenario = source_path("scenarios/example3_3_users.toml");
  ASSERT_EQ(run_smg("learn '" + scenario + "' --iterations 20 --quiet --out '" + (dir / "out").string() + "'").exit_code,
            0);
  const std::string evaluate =
      "evaluate '" + scenario + "' --policy '" + (dir / "out" / "policy.json").string() + "' --format json";
  const CliResult plain = run_smg(evaluate);
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_FALSE(json::parse(plain.out).contains("nashconv_bound"));
  EXPECT_FALSE(json::parse(plain.out)["metadata"]["options"].contains("bound"));

  const CliResult exact = run_smg(evaluate + " --bound information-relaxation");
  ASSERT_EQ(exact.exit_code, 0) << exact.err;
  const json doc = json::parse(exact.out);
  const json& b = doc["nashconv_bound"];
  EXPECT_EQ(b["kind"], "information relaxation");
  EXPECT_EQ(b["exact"], true);
  EXPECT_EQ(b["paths"], 27);
  EXPECT_EQ(b["standard_error"], 0.0);
  EXPECT_EQ(b["penalty"], "markov");
  EXPECT_FALSE(b.contains("seed"));
  EXPECT_EQ(doc["nashconv"]["method"], "history tree (exact)");
  EXPECT_GE(b["mean_per_user"].get<double>(), doc["nashconv"]["mean_per_user"].get<double>() - 1e-9);
  EXPECT_GT(doc["nashconv"]["mean_per_user"].get<double>(), 0);
  ASSERT_EQ(b["gains"].size(), 3u);
  EXPECT_EQ(doc["metadata"]["options"]["bound"]["kind"], "information-relaxation");
  // Everything else is as without the bound.
  json without = doc;
  without.erase("nashconv_bound");
  without["metadata"]["options"].erase("bound");
  EXPECT_EQ(without, json::parse(plain.out));

  const std::string sampled = evaluate + " --bound information-relaxation --bound-samples 20 --bound-penalty none";
  const CliResult s1 = run_smg(sampled), s2 = run_smg(sampled), s3 = run_smg(sampled + " --seed 2");
  ASSERT_EQ(s1.exit_code, 0) << s1.err;
  EXPECT_EQ(s1.out, s2.out);
  const json sdoc = json::parse(s1.out);
  const json& sb = sdoc["nashconv_bound"];
  EXPECT_EQ(sb["exact"], false);
  EXPECT_EQ(sb["paths"], 20);
  EXPECT_EQ(sb["seed"], 1);
  EXPECT_EQ(sb["penalty"], "none");
  EXPECT_GT(sb["standard_error"].get<double>(), 0);
  EXPECT_NEAR(sb["confidence_bound"].get<double>(),
              sb["mean_per_user"].get<double>() + 2 * sb["standard_error"].get<double>(), 1e-12);
  EXPECT_NE(json::parse(s3.out)["nashconv_bound"]["mean_per_user"], sb["mean_per_user"]);

  const CliResult table = run_smg("evaluate '" + scenario + "' --policy '" + (dir / "out" / "policy.json").string() +
                                  "' --bound information-relaxation");
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("NashConv bound ≤"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("information relaxation (exact, 27 paths, penalty markov)"), std::string::npos);
  const CliResult bad = run_smg("evaluate '" + scenario + "' --policy '" + (dir / "out" / "policy.json").string() +
                                "' --bound relaxed");
  EXPECT_NE(bad.exit_code, 0);
}

// smg learn --bound information-relaxation puts the final policy's bound into learn.json.
TEST(LearnCli, InformationRelaxationBoundOfTheFinalPolicy) {
  const std::string scenario = source_path("scenarios/example3_3_users.toml");
  const CliResult r = run_smg("learn '" + scenario + "' --iterations 20 --format json --quiet --bound information-relaxation");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json doc = json::parse(r.out);
  ASSERT_TRUE(doc.contains("nashconv_bound"));
  EXPECT_EQ(doc["nashconv_bound"]["exact"], true);
  EXPECT_GE(doc["nashconv_bound"]["mean_per_user"].get<double>(),
            doc["nashconv"].back()["mean_per_user"].get<double>() - 1e-9);
  EXPECT_EQ(doc["metadata"]["options"]["bound"]["samples"], 1000);
  const CliResult plain = run_smg("learn '" + scenario + "' --iterations 20 --format json --quiet");
  EXPECT_FALSE(json::parse(plain.out).contains("nashconv_bound"));
}

TEST(EvaluateCli, RejectsBadPolicyFiles) {
  TempDir dir;
  const std::string scenario = source_path("scenarios/example3_3_users.toml");
  ASSERT_EQ(run_smg("learn '" + scenario + "' --iterations 3 --quiet --out '" + (dir / "out").string() + "'").exit_code,
            0);
  const json good = json::parse(read_text(dir / "out" / "policy.json"));
  auto rejected = [&](json policy, const std::string& message) {
    write_text(dir / "p.json", policy.dump());
    const CliResult r = run_smg("evaluate '" + scenario + "' --policy '" + (dir / "p.json").string() + "'");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
  };
  json missing = good;
  missing["policy"][1]["states"].erase(5);
  rejected(missing, "policy[1].states: state (t = 1, level = 2, b = 2) is missing");
  json sum = good;
  sum["policy"][0]["states"][0]["actions"][0]["p"] = 2.0;
  rejected(sum, "policy[0].states[0].actions: probabilities sum to");
  json infeasible = good;
  infeasible["policy"][0]["states"][0]["actions"][0]["c"] = 6;  // b = 0 and c > d
  rejected(infeasible, "is not feasible at b = 0");
  json users = good;
  users["users"] = 4;
  rejected(users, "but the scenario has 3 users");
  write_text(dir / "p.json", "{not json");
  const CliResult r = run_smg("evaluate '" + scenario + "' --policy '" + (dir / "p.json").string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("not valid JSON"), std::string::npos);
  const CliResult lattice =
      run_smg("evaluate '" + scenario + "' --policy '" + (dir / "out" / "policy.json").string() + "' --method lattice");
  EXPECT_EQ(lattice.exit_code, 2);  // the flag does not fit this policy: bad usage
  EXPECT_NE(lattice.err.find("lattice is exact only when"), std::string::npos) << lattice.err;
}

}  // namespace
}  // namespace smg::testing

namespace smg::testing {
namespace {

// Example 5's chain and prices with households of the given [[users]] tables.
std::string example5_households(const std::string& users) {
  return "name = \"Example 5 households\"\n[renewables]\nforecast = [10, 2]\nlevels = [1, 0, -1]\n"
         "initial = [0, 1, 0]\ntransition = [[0.3, 0.4, 0.3], [0.3, 0.4, 0.3], [0.3, 0.4, 0.3]]\n"
         "[pricing]\nalpha = 1\nbeta = 1.5\ngamma1 = 1\ngamma2 = 1\n" +
         users;
}

const std::string kBatteryUsers =
    "[[users]]\ncount = 2\nutility = [0, 0.9, 1.8, 1.8, 1.8]\ndmin = 1\ndmax = 3\nbmax = 3\ncmax = 4\n"
    "charge_efficiency = 0.948683\ndischarge_efficiency = 0.948683\nstanding_loss = 0.01\nthroughput_cost = 0.01\n"
    "[[users]]\ncount = 3\nutility = [0, 0.9, 1.8, 1.8, 1.8]\ndmin = 1\ndmax = 3\ncmax = 4\ngeneration_share = 0.1\n";

TEST(LearnCli, BatteryScenarioWritesTheStorageProfile) {
  TempDir dir;
  write_text(dir / "h.toml", example5_households(kBatteryUsers));
  const CliResult r = run_smg("learn '" + (dir / "h.toml").string() + "' --iterations 200 --quiet --out '" +
                              (dir / "out").string() + "' --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = read_csv(dir / "out" / "storage_profile.csv");
  ASSERT_EQ(rows.size(), 1u + 2 * 2 * 3);  // header + 2 classes × 2 stages × 3 levels
  EXPECT_EQ(rows[0], (std::vector<std::string>{"class", "count", "bmax", "t", "level", "omega", "e", "probability",
                                               "soc", "charge", "discharge", "lost", "curtailed", "generation",
                                               "storage_cost", "price", "loss_value"}));
  // Per row, E[lost] = (1 − η_c)·E[charge] + (1/η_d − 1)·E[discharge] + λ·E[SoC] (the losses are
  // linear in the flows), and own generation is κ·e.
  const double eta = 0.948683;
  double generation = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const double p = std::stod(rows[k][7]), soc = std::stod(rows[k][8]), charge = std::stod(rows[k][9]),
                 discharge = std::stod(rows[k][10]), lost = std::stod(rows[k][11]);
    if (rows[k][0] == "1") {
      EXPECT_NEAR(lost, (1 - eta) * charge + (1 / eta - 1) * discharge + 0.01 * soc, 1e-9) << "row " << k;
    }
    if (rows[k][0] == "2") {
      EXPECT_NEAR(std::stod(rows[k][13]), 0.1 * std::stod(rows[k][6]), 1e-12);
      generation += p * std::stod(rows[k][13]);
    }
  }
  EXPECT_NEAR(generation, 0.1 * 10 + 0.1 * 2, 1e-9);  // κ·E[e] over the two stages: e¹ = 10, E[e²] = 2
  // The policy file round-trips through evaluate with the same values.
  const json learned = json::parse(r.out);
  const CliResult e = run_smg("evaluate '" + (dir / "h.toml").string() + "' --policy '" +
                              (dir / "out" / "policy.json").string() + "' --format json");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const json evaluated = json::parse(e.out);
  for (std::size_t i = 0; i < 2; ++i)
    EXPECT_NEAR(evaluated["values"][i].get<double>(), learned["values"][i].get<double>(), 1e-9);
}

TEST(SolveCli, BatteryKeysKeepTheDemandGameOnlyWhereItLifts) {
  TempDir dir;
  const std::string linear =
      "[[users]]\ncount = 2\ntheta = 1.2\ndmax = 3\nbmax = 2\ncmax = 6\ncharge_efficiency = 0.9\n"
      "discharge_limit = 1\nthroughput_cost = 0.05\ngeneration = [1, 0]\n"
      "[[users]]\ntheta = 0.9\ndmax = 3\ncmax = 4\ngeneration_share = 0.15\n";
  write_text(dir / "ok.toml", example5_households(linear));
  const CliResult ok = run_smg("solve '" + (dir / "ok.toml").string() + "' --format json");
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  const json doc = json::parse(ok.out);
  EXPECT_LE(std::abs(doc["storage_nashconv"]["mean_per_user"].get<double>()), 1e-9);
  EXPECT_EQ(doc["storage_nashconv"]["method"], "markov MDP (exact)");
  // A battery that starts charged and loses energy: refused, with the file, the user and why.
  write_text(dir / "full.toml", example5_households(linear + "[[users]]\ntheta = 1\ndmax = 2\nbmax = 1\ncmax = 3\n"
                                                             "initial_storage = 1\nstanding_loss = 0.1\n"));
  // (smg price prices such a scenario against the storage game G1 instead: docs/pricing.md.)
  for (const char* command : {"solve"}) {
    const CliResult r = run_smg(std::string(command) + " '" + (dir / "full.toml").string() + "'");
    EXPECT_EQ(r.exit_code, 1) << command;
    // The group's line and key: its [[users]] header is line 27 of the file.
    EXPECT_NE(r.err.find((dir / "full.toml").string() + ":27: users[2].initial_storage: user 4 has a battery with "
                                                        "losses, rate limits or costs and initial storage b¹ = 1"),
              std::string::npos)
        << r.err;
    EXPECT_TRUE(r.out.empty());
  }
}

TEST(LearnCli, BundledHouseholdScenarioLearnsAndEvaluates) {
  TempDir dir;
  const std::string scenario = source_path("scenarios/pvdaq_hourly_households.toml");
  const CliResult r = run_smg("learn '" + scenario + "' --iterations 30 --nashconv markov --quiet --out '" +
                              (dir / "out").string() + "' --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json doc = json::parse(r.out);
  EXPECT_EQ(doc["users"], 1000);
  EXPECT_EQ(doc["classes"].size(), 4u);
  EXPECT_LT(doc["nashconv"].back()["mean_per_user"].get<double>(), doc["nashconv"][0]["mean_per_user"].get<double>());
  const auto rows = read_csv(dir / "out" / "storage_profile.csv");
  EXPECT_EQ(rows.size(), 1u + 3 * 24 * 3);  // classes 2 (PV), 3 (PV + battery), 4 (battery)
  const CliResult solve = run_smg("solve '" + scenario + "'");
  EXPECT_EQ(solve.exit_code, 1);
  EXPECT_NE(solve.err.find("utility table"), std::string::npos) << solve.err;
}

}  // namespace
}  // namespace smg::testing
