#include "smg/io/storage_files.hpp"

#include <gtest/gtest.h>

#include "cli_runner.hpp"
#include "smg/io/scenario_file.hpp"
#include "smg/model/error.hpp"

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

}  // namespace
}  // namespace smg
