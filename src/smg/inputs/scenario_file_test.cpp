#include "smg/inputs/scenario_file.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "cli_runner.hpp"
#include "smg/storage_game/storage_game.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

const std::string kHead = R"(
[renewables]
forecast = [10, 20, 30]
levels = [1, 0]
transition = [[[0.5, 0.5], ["1/3", "2/3"]], [[1, 0], [0, 1]]]
initial = ["1/4", 0.75]
[pricing]
alpha = 2
beta = 1
gamma1 = 1.5
gamma2 = 0.5
[pricing.grid]
alpha = { from = 1, to = 2, count = 5 }
beta = [3, 4]
)";

std::string message_of(const std::string& text) {
  try {
    parse_scenario(text, "s.toml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioFile, ReadsPerTransitionMatricesFractionsRangesAndGroups) {
  const Scenario s = parse_scenario(kHead + R"(
[[users]]
theta = [1.5, 2.5]
dmin = 1
dmax = 3
[[users]]
count = 3
theta = 0.7
dmax = 2
bmax = 1
initial_storage = 1
)",
                                    "s.toml");
  EXPECT_EQ(s.chain.stages(), 3);
  EXPECT_FALSE(s.chain.shared_transition());
  EXPECT_DOUBLE_EQ(s.chain.transition(0, 1, 0), 1.0 / 3);
  EXPECT_EQ(s.chain.transition(1, 0, 0), 1.0);
  EXPECT_EQ(s.chain.initial(), (std::vector<double>{0.25, 0.75}));
  ASSERT_TRUE(s.grid);
  EXPECT_EQ(s.grid->alpha, (std::vector<double>{1, 1.25, 1.5, 1.75, 2}));
  EXPECT_EQ(s.grid->beta, (std::vector<double>{3, 4}));
  EXPECT_FALSE(s.leader);
  ASSERT_EQ(s.users.size(), 5u);
  EXPECT_EQ(s.users.theta, (std::vector<double>{1.5, 2.5, 0.7, 0.7, 0.7}));
  EXPECT_EQ(s.users.dmin, (std::vector<std::int32_t>{1, 1, 0, 0, 0}));
  EXPECT_EQ(s.users.cmax, (std::vector<std::int32_t>{3, 3, 3, 3, 3}));  // default dmax + bmax
  EXPECT_EQ(s.users.initial_storage, (std::vector<std::int32_t>{0, 0, 1, 1, 1}));
  EXPECT_EQ(s.pricing.gamma1, 1.5);
}

TEST(ScenarioFile, DrawnThetaIsSeededInRangeAndReproducible) {
  const std::string uniform =
      kHead +
      "[[users]]\ncount = 20000\ndmax = 4\ntheta = { distribution = \"uniform\", low = 0.9, high = 1.5, seed = 7 }\n";
  const Scenario a = parse_scenario(uniform, "a"), b = parse_scenario(uniform, "b");
  EXPECT_EQ(a.users.theta, b.users.theta);
  const auto [lo, hi] = std::minmax_element(a.users.theta.begin(), a.users.theta.end());
  EXPECT_GE(*lo, 0.9);
  EXPECT_LT(*hi, 1.5);
  double mean = 0;
  for (double t : a.users.theta) mean += t / 20000;
  EXPECT_NEAR(mean, 1.2, 0.01);  // sd of the mean: 0.6/√12/√20000 ≈ 0.0012
  std::string other = uniform;
  other.replace(other.find("seed = 7"), 8, "seed = 8");
  EXPECT_NE(parse_scenario(other, "c").users.theta, a.users.theta);

  // Normal truncated to θ > 0: mean 0.1, sd 1 puts 46 % of the mass below 0.
  const Scenario n = parse_scenario(
      kHead +
          "[[users]]\ncount = 20000\ndmax = 4\ntheta = { distribution = \"normal\", mean = 0.1, sd = 1, seed = 3 }\n",
      "n");
  EXPECT_GT(*std::min_element(n.users.theta.begin(), n.users.theta.end()), 0.0);
  EXPECT_EQ(
      message_of(kHead +
                 "[[users]]\ncount = 2\ndmax = 4\ntheta = { distribution = \"normal\", mean = -5, sd = 1, seed = 3 }\n")
          .find("s.toml:"),
      0u);
}

TEST(ScenarioFile, MessagesNameTheLineAndKey) {
  const std::string m = message_of(kHead + "[[users]]\ntheta = 1\ndmax = 2\ndmaxx = 3\n");
  EXPECT_NE(m.find("s.toml:18: users[0].dmaxx: unknown key (did you mean 'dmax'?)"), std::string::npos) << m;
  const std::string g = message_of(kHead + "[[users]]\ntheta = 1\ndmax = 2\n" + "[solver]\nmethod = \"newton\"\n");
  EXPECT_NE(g.find("solver.method"), std::string::npos) << g;
  const std::string grid = message_of(std::string(kHead).replace(kHead.find("beta = [3, 4]"), 13, "beta = [3, -4]") +
                                      "[[users]]\ntheta = 1\ndmax = 2\n");
  EXPECT_NE(grid.find("pricing.grid.beta[1]"), std::string::npos) << grid;
  EXPECT_NE(grid.find("s.toml:14:"), std::string::npos) << grid;
}

TEST(ScenarioFile, ReadsBatteryPhysicsAndOwnGeneration) {
  const Scenario s = parse_scenario(kHead + R"(
[[users]]
count = 2
theta = 1
dmax = 2
bmax = 3
charge_efficiency = 0.9
discharge_efficiency = 0.95
standing_loss = 0.01
charge_limit = 2
discharge_limit = 1.5
throughput_cost = 0.02
holding_cost = 0.001
generation_share = 0.05
[[users]]
theta = 1
dmax = 2
generation = [0, 1.5, 2]
[[users]]
theta = 1
dmax = 2
)",
                                    "s.toml");
  ASSERT_EQ(s.users.physics_index, (std::vector<std::int32_t>{0, 0, 1, 2}));
  const StoragePhysics& p = s.users.storage_physics(0);
  EXPECT_EQ(p.charge_efficiency, 0.9);
  EXPECT_EQ(p.discharge_efficiency, 0.95);
  EXPECT_EQ(p.standing_loss, 0.01);
  EXPECT_EQ(p.charge_limit, 2);
  EXPECT_EQ(p.discharge_limit, 1.5);
  EXPECT_EQ(p.throughput_cost, 0.02);
  EXPECT_EQ(p.holding_cost, 0.001);
  EXPECT_EQ(p.own_generation(1, 20), 1.0);
  EXPECT_EQ(s.users.storage_physics(2).own_generation(1, 20), 1.5);
  EXPECT_TRUE(s.users.storage_physics(3).is_default());
  // Without any key every user has the defaults and nothing per user is stored.
  const Scenario plain = parse_scenario(kHead + "[[users]]\ntheta = 1\ndmax = 2\nbmax = 1\n", "s.toml");
  EXPECT_TRUE(plain.users.physics_index.empty());
  EXPECT_TRUE(plain.users.storage_physics(0).is_default());
}

TEST(ScenarioFile, BatteryMessagesNameTheLineKeyAndWhatIsAllowed) {
  const std::string users = "[[users]]\ntheta = 1\ndmax = 2\nbmax = 2\n";  // lines 15-18
  const std::pair<std::string, std::string> cases[] = {
      {"charge_efficiency = 1.2", "s.toml:19: users[0].charge_efficiency: value 1.2 is not allowed, must be in (0, 1]"},
      {"discharge_efficiency = 0",
       "s.toml:19: users[0].discharge_efficiency: value 0 is not allowed, must be in (0, 1]"},
      {"standing_loss = 1", "s.toml:19: users[0].standing_loss: value 1 is not allowed, must be in [0, 1)"},
      {"charge_limit = -1", "s.toml:19: users[0].charge_limit: value -1 is not allowed, must be ≥ 0"},
      {"discharge_limit = \"5\"", "s.toml:19: users[0].discharge_limit: is a string, must be a number"},
      {"throughput_cost = -0.1", "s.toml:19: users[0].throughput_cost: value -0.1 is not allowed, must be a finite"},
      {"holding_cost = inf", "s.toml:19: users[0].holding_cost: value inf is not allowed, must be a finite number"},
      {"generation_share = -1", "s.toml:19: users[0].generation_share: value -1 is not allowed, must be a finite"},
      {"generation = [1, 2]", "s.toml:19: users[0].generation: has 2 values but the horizon has T = 3 stages"},
      {"generation = [1, -2, 3]", "s.toml:19: users[0].generation[1]: value -2 is not allowed"},
      {"generation = []", "s.toml:19: users[0].generation: is empty"},
      {"generation = [1, 2, 3]\ngeneration_share = 1", "users[0].generation: is given together with generation_share"},
      {"charge_efficency = 0.9", "users[0].charge_efficency: unknown key (did you mean 'charge_efficiency'?)"},
  };
  for (const auto& [line, expected] : cases) {
    const std::string m = message_of(kHead + users + line + "\n");
    EXPECT_NE(m.find(expected), std::string::npos) << line << "\n" << m;
  }
  const std::string no_battery = message_of(kHead + "[[users]]\ntheta = 1\ndmax = 2\nholding_cost = 0.1\n");
  EXPECT_NE(no_battery.find("s.toml:18: users[0].holding_cost: is a battery key but this group has no storage "
                            "(bmax = 0); remove it or give bmax > 0"),
            std::string::npos)
      << no_battery;
}

// Issue 25.2: own generation of 2^31 units or more wrapped around in int32 in the check
// cmax ≥ dmax + bmax + ĝ, which was then skipped (smg price switched games, smg solve reported
// NE gap 0 for a wrong answer). Every count of units is now limited to kMaxUnits, named with
// its key and the limit, whether from generation, generation_share or a group built in code.
TEST(ScenarioFile, UnitsBeyondTheLimitAreRefusedWithTheKeyAndTheLimit) {
  const std::string users = "[[users]]\ntheta = 1\ndmax = 2\nbmax = 2\ncmax = 536870911\n";  // lines 15-19
  const std::pair<std::string, std::string> cases[] = {
      {"generation = [0, 2147483642, 0]",
       "s.toml:20: users[0].generation[1]: gives own generation g = 2147483642 units at stage 2, level 1: more than "
       "the limit of 536870911 units"},
      {"generation = [0, 536870912, 0]", "users[0].generation[1]: gives own generation g = 536870912 units"},
      // forecast 20 + level 1 at stage 2: g = 3.1e7 · 21
      {"generation_share = 3.1e7",
       "s.toml:20: users[0].generation_share: gives own generation g = 651000000 units at stage 2, level 1"},
  };
  for (const auto& [line, expected] : cases) {
    const std::string m = message_of(kHead + users + line + "\n");
    EXPECT_NE(m.find(expected), std::string::npos) << line << "\n" << m;
  }
  EXPECT_EQ(message_of(kHead + "[[users]]\ntheta = 1\ndmax = 2\nbmax = 2\ncmax = 536870911\ngeneration = [0, "
                               "536870907, 0]\n"),
            "");
  EXPECT_NE(message_of(kHead + "[[users]]\ntheta = 1\ndmax = 2\ncmax = 536870912\n")
                .find("users[0].cmax: value 536870912 is more than the limit of 536870911 units"),
            std::string::npos)
      << message_of(kHead + "[[users]]\ntheta = 1\ndmax = 2\ncmax = 536870912\n");
  // A group built in code (Python) meets the same limit.
  UserGroup g;
  g.theta = {1};
  g.dmax = 2;
  g.bmax = 1;
  g.cmax = std::numeric_limits<std::int32_t>::max();
  try {
    g.validate();
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.key(), "users[0].cmax");
    EXPECT_NE(std::string(e.what()).find("more than the limit of 536870911 units"), std::string::npos) << e.what();
  }
}

// Issue 25: a number of units out of the reader's range was refused with "must be in
// -536870911..536870911", a negative lower bound for counts of energy units that cannot be
// negative. Every such key now says the bound it breaks: the limit of units above, ≥ 0 below;
// within range a negative value gets its group check's message.
TEST(ScenarioFile, AnAmountOfUnitsOutOfRangeSaysTheBoundItBreaksNeverANegativeOne) {
  for (const char* key : {"dmin", "dmax", "bmax", "cmax", "initial_storage"}) {
    SCOPED_TRACE(key);
    auto group = [&](const std::string& value) {
      std::string text = "[[users]]\ntheta = 1\n";
      for (const char* other : {"dmin", "dmax", "bmax", "cmax", "initial_storage"})
        if (std::string(other) != key)
          text += std::string(other) +
                  (std::string(other) == "dmin" || std::string(other) == "initial_storage" ? " = 0\n" : " = 4\n");
      return message_of(kHead + text + key + " = " + value + "\n");
    };
    const std::string huge = group("536870912");
    EXPECT_NE(huge.find(std::string("users[0].") + key + ": value 536870912 is more than the limit of 536870911 units"),
              std::string::npos)
        << huge;
    const std::string far_below = group("-9000000000");
    EXPECT_NE(far_below.find(std::string("users[0].") + key + ": value -9000000000 is not allowed, must be ≥ 0"),
              std::string::npos)
        << far_below;
    for (const std::string& m : {huge, far_below, group("-1")}) EXPECT_EQ(m.find("-536870911"), std::string::npos) << m;
  }
  // Within the range a negative amount gets its check's message, which says what is right.
  EXPECT_NE(message_of(kHead + "[[users]]\ntheta = 1\ndmax = 2\ncmax = -1\n")
                .find("users[0].cmax: value -1 is not allowed, must be ≥ 0"),
            std::string::npos);
  EXPECT_NE(message_of(kHead + "[[users]]\ntheta = 1\ndmax = 2\nbmax = -3\n")
                .find("users[0].bmax: value -3 is not allowed, must be ≥ 0"),
            std::string::npos);
}

// Issue 25.5: a NUL in a [units] string reached the report's HTML raw. Control characters
// in names and units are refused with the key; the HTML escapes any that come from code.
TEST(ScenarioFile, ControlCharactersInNamesAndUnitsAreRefused) {
  const std::string users = "[[users]]\ntheta = 1\ndmax = 2\n";
  const std::string nul = message_of(kHead + users + "[units]\nenergy = \"kW\\u0000h\"\n");
  EXPECT_NE(nul.find("units.energy: holds the control character U+0000 at position 3; a name or unit must be "
                     "printable text"),
            std::string::npos)
      << nul;
  const std::string esc = message_of("name = \"a\\u001b[31m\"\n" + kHead + users);
  EXPECT_NE(esc.find("s.toml:1: name: holds the control character U+001B at position 2"), std::string::npos) << esc;
  EXPECT_EQ(message_of(kHead + users + "[units]\nenergy = \"kWh\"\nmoney = \"€\"\n"), "");
}

TEST(ScenarioFile, HistogramsOfThetaGiveCountsUsersAtEachValue) {
  const Scenario s = parse_scenario(kHead + R"(
[[users]]
theta = [0.9, 1.2, 1.5]
counts = [2, 1, 3]
dmax = 2
[[users]]
count = 4
theta = [2.0, 0.9]
counts = [3, 1]
dmax = 2
)",
                                    "s.toml");
  EXPECT_EQ(s.users.theta, (std::vector<double>{0.9, 0.9, 1.2, 1.5, 1.5, 1.5, 2.0, 2.0, 2.0, 0.9}));
  EXPECT_EQ(s.users.dmax, std::vector<std::int32_t>(10, 2));
}

TEST(ScenarioFile, DiscretisedDistributionsGiveEqualProbabilityClassesAtTheirConditionalMeans) {
  const Scenario u = parse_scenario(
      kHead +
          "[[users]]\ncount = 10\ndmax = 4\ntheta = { distribution = \"uniform\", low = 1, high = 2, classes = 4 }\n",
      "u");
  // Bins [1, 1.25], [1.25, 1.5], ...: means 1.125, 1.375, 1.625, 1.875; 10 = 3 + 3 + 2 + 2 users.
  EXPECT_EQ(u.users.theta, (std::vector<double>{1.125, 1.125, 1.125, 1.375, 1.375, 1.375, 1.625, 1.625, 1.875, 1.875}));
  // Normal(1, 0.5) truncated to θ > 0 in 1000 classes: the classes' mean is the truncated
  // mean μ + σ·φ(α)/(1 − Φ(α)), α = −μ/σ = −2, and every θ > 0.
  ThetaDistribution d{ThetaDistribution::Kind::Normal, 1, 0.5, 0, 1000};
  const auto bins = d.discretise(1000);
  ASSERT_EQ(bins.size(), 1000u);
  double mean = 0;
  for (std::size_t k = 0; k < bins.size(); ++k) {
    EXPECT_GT(bins[k].first, 0);
    if (k > 0) {
      EXPECT_GT(bins[k].first, bins[k - 1].first);
    }
    EXPECT_EQ(bins[k].second, 1);
    mean += bins[k].first / 1000;
  }
  const double alpha = -2, phi = std::exp(-0.5 * alpha * alpha) / std::sqrt(2 * M_PI);
  const double tail = 0.5 * std::erfc(-alpha / std::sqrt(2.0));
  EXPECT_NEAR(mean, 1 + 0.5 * phi / (1 - tail), 1e-9);
  // Two classes of N(1, 1) truncated at 0: the upper half's mean is above the median.
  const auto two = ThetaDistribution{ThetaDistribution::Kind::Normal, 1, 1, 0, 2}.discretise(5);
  EXPECT_EQ(two[0].second, 3);
  EXPECT_EQ(two[1].second, 2);
  EXPECT_LT(two[0].first, two[1].first);
}

TEST(ScenarioFile, BadHistogramsAreNamedWithTheirLine) {
  auto message = [](const std::string& users) { return message_of(kHead + "[[users]]\ndmax = 2\n" + users); };
  EXPECT_NE(message("theta = [1, 2]\ncounts = [3, 4]\ncount = 8\n")
                .find("s.toml:18: users[0].counts: sum to 7 users but count = 8"),
            std::string::npos)
      << message("theta = [1, 2]\ncounts = [3, 4]\ncount = 8\n");
  EXPECT_NE(message("theta = [1, 2]\ncounts = [3, 0]\n")
                .find("users[0].counts[1]: value 0 is not allowed: a class of "
                      "zero users"),
            std::string::npos);
  EXPECT_NE(message("theta = [1, 2, 3]\ncounts = [3, 4]\n").find("users[0].counts: has 2 values but theta has 3"),
            std::string::npos);
  EXPECT_NE(message("utility = [0, 1, 2]\ncounts = [3]\n").find("users[0].counts: needs a list theta"),
            std::string::npos);
  EXPECT_NE(message("theta = [1, 2]\ncounts = []\n").find("users[0].counts: is empty"), std::string::npos);
  EXPECT_NE(message("theta = [1, 2]\ncounts = [1.5, 2]\n").find("users[0].counts[0]: is a floating-point number"),
            std::string::npos);
  const std::string k0 = message("theta = { distribution = \"uniform\", low = 1, high = 2, classes = 0 }\n");
  EXPECT_NE(k0.find("s.toml:17: users[0].theta.classes: value 0 is out of range, must be in 1.."), std::string::npos)
      << k0;
  EXPECT_NE(message("count = 3\ntheta = { distribution = \"uniform\", low = 1, high = 2, classes = 4 }\n")
                .find("users[0].theta.classes: value 4 is more than count = 3: some classes would have zero users"),
            std::string::npos);
  EXPECT_NE(message("count = 3\ntheta = { distribution = \"normal\", mean = 1, sd = 1, classes = 2, seed = 1 }\n")
                .find("users[0].theta.classes: is given together with seed"),
            std::string::npos);
  EXPECT_NE(message("count = 3\ntheta = { distribution = \"normal\", mean = 1, sd = 1 }\n")
                .find("users[0].theta.seed: is missing; a drawn θ needs a seed"),
            std::string::npos);
}

TEST(ScenarioFile, TheMillionUserScenarioIsOneHundredClasses) {
  const Scenario s = load_scenario(testing::source_path("scenarios/storage_1m_users_100_classes.toml"));
  ASSERT_EQ(s.users.size(), 1'000'000u);
  EXPECT_NEAR(s.users.theta.front(), 0.802, 1e-15);
  EXPECT_NEAR(s.users.theta.back(), 1.198, 1e-15);
  EXPECT_NEAR(s.users.theta[10'000], 0.806, 1e-15);
  const StorageGame game(s);
  ASSERT_EQ(game.classes(), 100u);
  for (std::size_t i = 0; i < 100; ++i) EXPECT_EQ(game.count(i), 10'000);
  EXPECT_EQ(game.storage_levels(0), 5);
  EXPECT_EQ(game.actions_per_stage(0, 0, 0), 105u);
}

TEST(ScenarioFile, BundledScenariosLoad) {
  const Scenario e1 = load_scenario(testing::source_path("scenarios/example2_50_users.toml"));
  EXPECT_EQ(e1.users.size(), 50u);
  EXPECT_EQ(e1.chain.stage_games(), 21);
  EXPECT_DOUBLE_EQ(e1.chain.transition(0, 0, 0), 5.0 / 11);
  EXPECT_DOUBLE_EQ(e1.chain.transition(0, 2, 1), 4.0 / 9);
  EXPECT_EQ(e1.users.theta[49], 1.01);
  EXPECT_EQ(e1.users.theta[10], 0.9);
  ASSERT_TRUE(e1.leader);
  EXPECT_EQ(e1.leader->target, 70);
}

// Hostile input must not reach toml++'s recursion (it recursed once per key part and
// per nesting level until the stack ended: a segmentation fault at 80 KB).
TEST(ScenarioFile, DeepDottedKeysAndNestingAreRefusedBeforeParsing) {
  std::string key = "a";
  for (int i = 0; i < 40000; ++i) key += ".a";
  EXPECT_EQ(message_of(kHead + key + " = 1\n"),
            "s.toml:15: a dotted key has more than 32 parts, more than any scenario needs (at most 3)");
  EXPECT_EQ(message_of(kHead + "[" + key + "]\n"),
            "s.toml:15: a dotted key has more than 32 parts, more than any scenario needs (at most 3)");
  const std::string deep = "x = " + std::string(50000, '[') + std::string(50000, ']') + "\n";
  EXPECT_EQ(message_of(kHead + deep),
            "s.toml:15: arrays and tables nest more than 32 deep, more than any scenario needs (at most 4)");
  std::string tables = "x = ";
  for (int i = 0; i < 50000; ++i) tables += "{a = ";
  EXPECT_NE(message_of(kHead + tables + "\n").find("s.toml:15: arrays and tables nest more than 32 deep"),
            std::string::npos);
  // Brackets, dots and '#' inside strings and comments are not structure.
  const std::string users = "[[users]]\ntheta = 1\ndmax = 2\n";
  EXPECT_NO_THROW(parse_scenario("name = \"" + std::string(100, '[') + key.substr(0, 200) + "\"\n" +
                                     "description = '''\n" + std::string(100, '{') + "\n'''\n# " + key + "\n" + kHead +
                                     users,
                                 "s.toml"));
}

TEST(ScenarioFile, FileSizeAndLineLengthAreLimited) {
  const std::string users = "[[users]]\ntheta = 1\ndmax = 2\n";
  const std::string long_line = "# " + std::string(std::size_t{17} << 20, 'x') + "\n";
  EXPECT_EQ(message_of(kHead + long_line + users),
            "s.toml:15: the line is 17825794 characters long, more than the limit of 16777216 for a scenario file");
  EXPECT_EQ(message_of(std::string((std::size_t{64} << 20) + 1, '\n')),
            "s.toml: is larger than the limit of 64 MB for a scenario file");
}

// θ = 1e308 was accepted and wrote null (an infinite payoff) into the JSON results.
TEST(ScenarioFile, PayoffsThatWouldNotStayFiniteAreRefused) {
  EXPECT_EQ(message_of(kHead + "[[users]]\ntheta = 1e308\ndmax = 4\n"),
            "s.toml:16: users[0].theta: θ = 1e+308 with cmax = 4 makes utilities H(c) = θ·c up to inf, beyond the "
            "±1e+200 smg computes payoffs in; scale the units of θ (and of prices and costs) down");
  EXPECT_NE(message_of(kHead + "[[users]]\nutility = [0, 1e250, 2e250]\ndmax = 2\n").find("users[0].utility[1]"),
            std::string::npos);
  const std::string users = "[[users]]\ntheta = 1\ndmax = 2\n";
  std::string alpha = kHead;
  alpha.replace(alpha.find("alpha = 2"), 9, "alpha = 1e300");
  EXPECT_NE(message_of(alpha + users).find("s.toml:8: pricing.alpha: the payment P·d at the largest demand"),
            std::string::npos)
      << message_of(alpha + users);
  const std::string leader = "[leader]\nunit_cost = 1\npenalty = 1e300\ntarget = 0\n";
  EXPECT_NE(message_of(kHead + leader + users).find("leader.penalty: the penalty ½·k·(D − e − r0)² reaches"),
            std::string::npos)
      << message_of(kHead + leader + users);
  EXPECT_NO_THROW(parse_scenario(
      kHead + "[leader]\nunit_cost = 1\npenalty = 1e20\ntarget = 0\n" + "[[users]]\ntheta = 1e150\ndmax = 4\n",
      "s.toml"));
}

// The parse's memory (its text and toml++'s document, 105 bytes per byte at its densest) is
// checked before the parse: 1 MB of TOML text is refused under a 20 MB budget, naming the
// source, its size, the estimate and the limit; the same text parses (and is refused for its
// unknown key) under the default budget.
TEST(ScenarioFile, ItsParseIsBudgetedBeforeParsing) {
  std::string text = "x = [";
  while (text.size() < (1u << 20)) text += "0,";
  text += "0]\n";
  setenv("SMG_MEMORY_LIMIT_MB", "20", 1);
  std::string refused;
  try {
    (void)parse_scenario(text, "big.toml");
  } catch (const Error& e) {
    refused = e.what();
  }
  unsetenv("SMG_MEMORY_LIMIT_MB");
  EXPECT_EQ(refused, fmt::format("big.toml: the scenario file of {} bytes would take about 0.111 GB of memory to parse "
                                 "(its text and about 105 bytes per byte), more than the 0.021 GB available "
                                 "(SMG_MEMORY_LIMIT_MB = 20); use a smaller scenario (fewer stages in "
                                 "renewables.forecast, fewer values) or a larger memory limit",
                                 text.size()));
  try {
    (void)parse_scenario(text, "big.toml");
    ADD_FAILURE() << "parsed";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).find("would take about"), std::string::npos) << e.what();
  }
}

// Issue 25: the parsed file (its text and toml++'s document) is still in memory while the
// scenario is built, so the build's estimate counts it. 300,000 users of dmax 2 over 6 stage
// games take 300,000 × (28 + 24 + 6) bytes = 17.4 MB, under a 20 MB budget (20.97 MB) with a
// short file; beside a 60 KB description (6.4 MB to parse: 61 KB × 106) they do not fit, though
// the parse alone does: refused by the estimate, naming users and the parse, before the users
// are allocated.
TEST(ScenarioFile, TheParsedDocumentIsCountedInTheBuildsEstimate) {
  const std::string users = "[[users]]\ncount = 300000\ntheta = 1\ndmax = 2\n";
  const std::string padded = "description = \"" + std::string(60000, 'x') + "\"\n" + kHead + users;
  setenv("SMG_MEMORY_LIMIT_MB", "20", 1);
  const std::string short_file = message_of(kHead + users);
  const std::string refused = message_of(padded);
  unsetenv("SMG_MEMORY_LIMIT_MB");
  EXPECT_EQ(short_file, "");
  const double parse_gb = static_cast<double>(padded.size()) * 106 / 1e9;
  const double total_gb = (300000.0 * 58 + static_cast<double>(padded.size()) * 106) / 1e9;
  EXPECT_NE(refused.find(fmt::format(": users: 300000 users over 6 stage games, with the parsed scenario file (about "
                                     "{:.3g} GB: its text and document), would take about {:.3g} GB of memory, more "
                                     "than the 0.021 GB available (SMG_MEMORY_LIMIT_MB = 20); reduce the group counts",
                                     parse_gb, total_gb)),
            std::string::npos)
      << refused;
  EXPECT_EQ(refused.rfind("s.toml:", 0), 0u) << refused;
  EXPECT_LT(parse_gb, 0.020) << "the parse alone fits";
  EXPECT_LT(300000.0 * 58 / 1e9, 0.020) << "the build alone fits";
}

}  // namespace
}  // namespace smg
