#include "smg/inputs/policy_reader.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <streambuf>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include "cli_runner.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/results/storage_files.hpp"
#include "smg/util/error.hpp"
#include "smg/util/text_file.hpp"
#include "storage_test_games.hpp"

namespace smg {
namespace {

std::string message_of(const std::string& text, const StorageGame& game) {
  try {
    std::istringstream in(text);
    read_policy(in, "p.json", game);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// The message the reader of the whole text gave for invalid JSON: nlohmann's, at the line and
// column of its byte (util/text_file's position_of on the whole text).
std::string whole_text_message(const std::string& text) {
  try {
    (void)Json::parse(text).size();
  } catch (const Json::parse_error& e) {
    const TextPosition p = position_of(text, e.byte - 1);
    const std::string what = e.what();
    return fmt::format("p.json:{}:{}: not valid JSON: {}", p.line, p.column, what.substr(what.find(": ") + 2));
  }
  return "";
}

std::string written(const StorageGame& game, const Policy& policy) {
  std::ostringstream out;
  write_policy_json(out, game, policy, nullptr);
  return out.str();
}

// The same document with the keys of every object in another order: reversed (the header
// after "policy", a state's t, level, b after its actions, p before c and d), or shuffled.
Json reordered(const Json& v, std::mt19937* shuffle) {
  if (v.is_array()) {
    Json out = Json::array();
    for (const Json& x : v) out.push_back(reordered(x, shuffle));
    return out;
  }
  if (!v.is_object()) return v;
  std::vector<std::string> keys;
  for (auto it = v.begin(); it != v.end(); ++it) keys.push_back(it.key());
  if (shuffle)
    std::shuffle(keys.begin(), keys.end(), *shuffle);
  else
    std::reverse(keys.begin(), keys.end());
  Json out = Json::object();
  for (const std::string& k : keys) out[k] = reordered(v[k], shuffle);
  return out;
}

// A random policy of a random game (fixed seeds) reads back to the same doubles: the writer
// prints the shortest form that reads back exactly, and the reader adds each to a 0.
TEST(PolicyReader, AWrittenPolicyReadsBackExactly) {
  testing::TempDir dir;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Scenario s = testing::tiny_scenario(
        seed, {2 + seed % 3, 3, 2, static_cast<std::int32_t>(seed % 2), 3, 2, 4, seed % 2 == 0, false});
    const StorageGame game(s);
    const Policy policy = testing::random_policy(game, 100 + seed, 0.4);
    const std::string text = written(game, policy);
    EXPECT_EQ(parse_policy(text, "p.json", game).probability, policy.probability) << seed;
    std::ofstream(dir / "policy.json", std::ios::binary) << text;
    EXPECT_EQ(read_policy_file(dir / "policy.json", game).probability, policy.probability) << seed;
  }
}

// A process's classes of the file (mpirun smg evaluate): every window of a random policy reads
// as the whole policy's slice for its classes, and a problem in a class outside the window is
// still found, with the whole reader's message.
TEST(PolicyReader, AWindowOfClassesReadsItsSliceAndChecksEveryClass) {
  testing::TinyGameSpec spec{7, 3, 2, 0, 3, 2, 4, true, false};
  spec.random_battery = true;  // classes of different sizes
  const StorageGame game(testing::tiny_scenario(11, spec));
  ASSERT_EQ(game.classes(), 7u);
  const Policy policy = testing::random_policy(game, 12, 0.3);
  const std::string text = written(game, policy);
  for (std::size_t first = 0; first <= game.classes(); ++first)
    for (std::size_t last = first; last <= game.classes(); ++last) {
      std::istringstream in(text);
      const Policy part = read_policy(in, "p.json", game, first, last);
      const std::vector<double> slice(
          policy.probability.begin() + static_cast<std::ptrdiff_t>(game.probabilities_of(0, first)),
          policy.probability.begin() + static_cast<std::ptrdiff_t>(game.probabilities_of(0, last)));
      EXPECT_EQ(part.probability, slice) << "classes [" << first << ", " << last << ")";
    }
  Json doc = Json::parse(text);
  doc["policy"][5]["states"][1]["actions"][0]["p"] = 2.5;  // class 6: its probabilities sum to more than 1
  const std::string whole = message_of(doc.dump(), game);
  ASSERT_NE(whole.find("policy[5].states[1].actions"), std::string::npos) << whole;
  for (const auto& [first, last] : {std::pair<std::size_t, std::size_t>{0, 3}, {6, 7}, {2, 2}}) {
    std::istringstream in(doc.dump());
    try {
      read_policy(in, "p.json", game, first, last);
      ADD_FAILURE() << "classes [" << first << ", " << last << ") read a wrong policy";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()), whole);
    }
  }
}

// A JSON object is unordered: the document in memory read any order, and so does the stream.
TEST(PolicyReader, KeysInAnyOrderReadTheSamePolicy) {
  const StorageGame game(testing::tiny_scenario(7, {3, 3, 2, 0, 3, 2, 4, true, false}));
  const Policy policy = testing::random_policy(game, 8, 0.3);
  const Json doc = Json::parse(written(game, policy));
  ASSERT_EQ(doc.begin().key(), "format");
  const Json reversed = reordered(doc, nullptr);
  ASSERT_EQ(reversed.begin().key(), "policy");
  ASSERT_EQ(reversed["policy"][0]["states"][0].begin().key(), "actions");
  ASSERT_EQ(reversed["policy"][0]["states"][0]["actions"][0].begin().key(), "p");
  EXPECT_EQ(parse_policy(reversed.dump(1), "p.json", game).probability, policy.probability);
  std::mt19937 rng(9);
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(parse_policy(reordered(doc, &rng).dump(), "p.json", game).probability, policy.probability) << k;
}

class PolicyReaderErrors : public ::testing::Test {
 protected:
  const Scenario scenario = load_scenario(testing::source_path("scenarios/example3_3_users.toml"));
  const StorageGame game{scenario};
  Json uniform() const { return policy_json(game, Policy::uniform(game), nullptr); }
  std::string message(const Json& doc) const { return message_of(reordered(doc, nullptr).dump(), game); }
};

// With the keys reversed, the problems are still raised in the order of the checks: the
// header before the entries, an entry's number before its states, a state's t before its
// actions, whatever comes first in the file.
TEST_F(PolicyReaderErrors, KeysInAnotherOrderKeepTheOrderOfTheChecks) {
  Json doc = uniform();
  doc["users"] = 4;
  doc["policy"][0]["states"][0]["actions"][0]["p"] = 2.0;
  EXPECT_EQ(message(doc), "p.json: users: is 4, but the scenario has 3 users");
  doc = uniform();
  doc["policy"][1]["class"] = 3;
  doc["policy"][1]["states"][0]["actions"][0]["p"] = 2.0;
  EXPECT_EQ(message(doc), "p.json: policy[1].class: must be 2 (class in order)");
  doc = uniform();
  doc["policy"][0]["states"][2]["t"] = 9;
  doc["policy"][0]["states"][2]["actions"][0]["d"] = 99;
  EXPECT_EQ(message(doc), "p.json: policy[0].states[2].t: is 9, must be in 1..3");
  doc = uniform();
  doc["policy"][0]["states"][2]["actions"][1]["p"] = -1;
  doc["policy"][0]["states"][2]["actions"][0]["d"] = 99;
  EXPECT_EQ(message(doc), fmt::format("p.json: policy[0].states[2].actions[0]: action (d = 99, c = {}) is not feasible "
                                      "at b = {} for class 1",
                                      doc["policy"][0]["states"][2]["actions"][0]["c"].dump(),
                                      doc["policy"][0]["states"][2]["b"].dump()));
  doc = uniform();
  doc["policy"][2]["states"].erase(4);
  doc["policy"][1]["count"] = 2;
  EXPECT_EQ(message(doc), "p.json: policy[1].count: is 2, but class 2 of the scenario has 1 user");
  doc = uniform();
  const Json gone = doc["policy"][2]["states"][4];
  doc["policy"][2]["states"].erase(4);
  EXPECT_EQ(message(doc), fmt::format("p.json: policy[2].states: state (t = {}, level = {}, b = {}) is missing; a "
                                      "policy must give every state",
                                      gone["t"].dump(), gone["level"].dump(), gone["b"].dump()));
  // Version 1, read after the policy: the entries are users.
  ASSERT_EQ(game.classes(), game.users());
  doc = uniform();
  doc["version"] = 1;
  for (Json& entry : doc["policy"]) entry["user"] = entry["class"];
  Json& action = doc["policy"][1]["states"][0]["actions"][0];
  action["c"] = 7;
  EXPECT_EQ(message(doc), fmt::format("p.json: policy[1].states[0].actions[0]: action (d = {}, c = 7) is not "
                                      "feasible at b = 0 for user 2",
                                      action["d"].dump()));
  doc["policy"].erase(2);
  EXPECT_EQ(message(doc), "p.json: policy: must be an array with one entry per user (3)");
}

// Invalid JSON anywhere is reported before any problem of the content, as when the document
// was parsed whole first; and a non-object document is read whole before it is refused.
TEST_F(PolicyReaderErrors, InvalidJsonComesFirst) {
  Json doc = uniform();
  doc["format"] = "smg";
  std::string text = doc.dump(1);
  text.pop_back();  // the closing brace
  EXPECT_EQ(message_of(text, game), whole_text_message(text));
  EXPECT_NE(message_of(text, game).find("not valid JSON"), std::string::npos);
  EXPECT_EQ(message_of("[1, 2] x", game), whole_text_message("[1, 2] x"));
  EXPECT_EQ(message_of("\"smg-policy\"", game),
            "p.json: is a string, must be an object {\"format\": \"smg-policy\", ...}");
}

TEST_F(PolicyReaderErrors, AKeyGivenTwiceIsRefused) {
  std::string text = uniform().dump();
  text.replace(text.find("\"t\":1,"), 6, "\"t\":1,\"t\":2,");
  EXPECT_EQ(message_of(text, game), "p.json: policy[0].states[0]: has the key \"t\" twice; a key may be given once");
  text = uniform().dump();
  text.replace(text.find("\"users\":3,"), 10, "\"users\":3,\"users\":3,");
  EXPECT_EQ(message_of(text, game), "p.json: has the key \"users\" twice; a key may be given once");
  text = uniform().dump();
  text.insert(text.size() - 1, ",\"policy\":[]");
  EXPECT_EQ(message_of(text, game), "p.json: has the key \"policy\" twice; a key may be given once");
  // Keys the reader does not use may repeat, as any other key it does not know.
  text = uniform().dump();
  text.insert(1, "\"note\":1,\"note\":[2],");
  EXPECT_EQ(message_of(text, game), "");
}

// The input is read in chunks of 64 KiB: errors just before, at and after a chunk's end name
// the line and column the text has there (util/text_file's position_of on the whole text,
// with nlohmann's byte for invalid JSON, as the reader of the whole text did).
TEST_F(PolicyReaderErrors, LineAndColumnAcrossChunks) {
  const auto filler = [](std::size_t n) {
    std::string s;
    for (std::size_t i = 0; i < n; ++i) s += i % 7 == 3 ? '\n' : ' ';
    return s;
  };
  for (const std::size_t boundary : {std::size_t{1} << 16, std::size_t{2} << 16})
    for (int delta = -70; delta <= 8; delta += (delta < -4 ? 33 : 1)) {
      const std::size_t at = static_cast<std::size_t>(static_cast<std::int64_t>(boundary) + delta);
      // A number beyond a double's range starting at `at`.
      const std::string head = "{\"format\": \"smg-policy\",";
      std::string text = head + filler(at - head.size() - 11) + "\"version\": 1e999}";
      ASSERT_EQ(text.find("1e999"), at);
      TextPosition p = position_of(text, at);
      EXPECT_EQ(message_of(text, game),
                fmt::format("p.json:{}:{}: the number 1e999 is beyond the range of a double (magnitude at most about "
                            "1.8e308)",
                            p.line, p.column))
          << at;
      // Invalid JSON at `at`.
      text = head + filler(at - head.size()) + "oops}";
      EXPECT_EQ(message_of(text, game), whole_text_message(text)) << at;
      // The 17th open bracket at `at`.
      text = head + filler(at - head.size() - 5 - 15) + "\"x\": " + std::string(30, '[');
      ASSERT_EQ(text.find('[') + 15, at);
      p = position_of(text, at);
      EXPECT_EQ(message_of(text, game),
                fmt::format("p.json:{}:{}: arrays and objects nest more than 16 deep, more than a policy file has (5)",
                            p.line, p.column))
          << at;
    }
}

TEST_F(PolicyReaderErrors, AnUnreadableFileIsNamed) {
  testing::TempDir dir;
  std::string expected;
  try {
    (void)read_text_file(dir.path(), "policy file", 1 << 20);
  } catch (const Error& e) {
    expected = e.what();
  }
  ASSERT_NE(expected.find("cannot read the policy file"), std::string::npos) << expected;
  try {
    (void)read_policy_file(dir.path(), game);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.what(), expected);
  }
}

#ifdef __GLIBC__
// An input that notes the heap in use (glibc's mallinfo2: small blocks and mapped ones) each
// time it hands out 64 KiB of `file`.
class HeapWatchInput : public std::streambuf {
 public:
  explicit HeapWatchInput(const std::filesystem::path& file)
      : in_(file, std::ios::binary), buffer_(1 << 16), baseline_(in_use()) {}
  std::size_t growth() const {
    const std::size_t top = std::max(peak_, in_use());
    return top > baseline_ ? top - baseline_ : 0;
  }

 protected:
  int_type underflow() override {
    peak_ = std::max(peak_, in_use());
    in_.read(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    const std::streamsize n = in_.gcount();
    setg(buffer_.data(), buffer_.data(), buffer_.data() + n);
    return n > 0 ? traits_type::to_int_type(buffer_[0]) : traits_type::eof();
  }

 private:
  static std::size_t in_use() {
    const struct mallinfo2 m = mallinfo2();
    return m.uordblks + m.hblkhd;
  }
  std::ifstream in_;
  std::vector<char> buffer_;
  std::size_t baseline_, peak_ = 0;
};

// The policy of 200 classes of the benchmark's setting (bench/storage_1k_users.toml with
// 200 users), uniform (every action written): a file of about 110 MB. Reading it grows the
// heap by the Policy and a mark per state, plus a little; the text alone would be 8 times that.
/// An endless stream of blanks (a FIFO that never ends, say).
class EndlessBlanks : public std::streambuf {
 protected:
  int_type underflow() override {
    std::fill(std::begin(block_), std::end(block_), ' ');
    setg(block_, block_, block_ + sizeof(block_));
    return traits_type::to_int_type(' ');
  }

 private:
  char block_[1 << 16];
};

// Blanks are valid JSON whitespace: without a bound an endless input would never end.
TEST(PolicyReader, AnInputLongerThanAnyPolicyOfTheGameIsRefused) {
  const Scenario s = testing::tiny_scenario(3, {2, 3, 2, 1, 3, 2, 4, false, false});
  const StorageGame game(s);
  EndlessBlanks blanks;
  std::istream in(&blanks);
  const std::uint64_t limit = max_policy_bytes(game);
  EXPECT_EQ(limit, (std::uint64_t{64} << 20) + 4096 * (game.probabilities() + game.states()));
  try {
    read_policy(in, "fifo", game);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), fmt::format("fifo: is longer than {} bytes, far more than a policy of this "
                                                 "scenario takes (a few hundred bytes per state and action); is "
                                                 "it the policy of another scenario?",
                                                 limit));
  }
}

TEST(PolicyReader, ALargePolicyIsReadWithoutItsTextInMemory) {
  std::ifstream bench(testing::source_path("bench/storage_1k_users.toml"));
  std::string toml((std::istreambuf_iterator<char>(bench)), std::istreambuf_iterator<char>());
  ASSERT_NE(toml.find("count = 1000"), std::string::npos);
  toml.replace(toml.find("count = 1000"), 12, "count = 200");
  const StorageGame game(parse_scenario(toml, "storage_200_users.toml"));
  ASSERT_EQ(game.classes(), 200u);
  testing::TempDir dir;
  {
    const Policy uniform = Policy::uniform(game);
    std::ofstream out(dir / "policy.json", std::ios::binary);
    write_policy_json(out, game, uniform, nullptr);
  }
  const std::size_t bound = game.probabilities() * sizeof(double) + game.states() + (std::size_t{2} << 20);
  const std::uintmax_t size = std::filesystem::file_size(dir / "policy.json");
  EXPECT_GT(size, 8 * bound);
  HeapWatchInput watch(dir / "policy.json");
  std::istream in(&watch);
  const Policy read = read_policy(in, "policy.json", game);
  EXPECT_LT(watch.growth(), bound) << "file " << size << " bytes";
  EXPECT_EQ(read.probability, Policy::uniform(game).probability);
}
#endif

}  // namespace
}  // namespace smg
