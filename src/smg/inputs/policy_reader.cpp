#include "smg/inputs/policy_reader.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <streambuf>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "smg/model/population.hpp"
#include "smg/util/error.hpp"
#include "smg/util/memory_budget.hpp"
#include "smg/util/text_file.hpp"

namespace smg {
namespace {

using Json = nlohmann::ordered_json;

constexpr double kSumTolerance = 1e-9;
/// A policy nests 5 deep (policy[c].states[j].actions[k]); deeper input is refused while it
/// is read.
constexpr int kMaxPolicyDepth = 16;

// ---------------------------------------------------------------------------------------------
// The input, with the line and column of a byte offset near the read position.

/// A stream buffer over `source` that reads it in chunks and counts the bytes and lines that
/// went by, so that an error can name its line and column without the text before it. The
/// parser reads one character at a time and looks back at most a couple of bytes: the last
/// kKeep bytes of a chunk stay in front of the next one.
class CountingInput : public std::streambuf {
 public:
  CountingInput(std::istream& source, const std::string& name, std::uint64_t max_bytes)
      : source_(source), name_(name), max_bytes_(max_bytes) {
    buffer_.resize(kKeep + kChunk);
    setg(buffer_.data(), buffer_.data(), buffer_.data());
  }

  /// Bytes handed to the parser so far.
  std::uint64_t consumed() const { return start_ + static_cast<std::uint64_t>(gptr() - eback()); }

  /// Line and column (1-based, as util/text_file's position_of) of byte `offset`, which must
  /// not be before the window (offset ≥ consumed() − kKeep); beyond consumed() it is the end.
  TextPosition position_of(std::uint64_t offset) const {
    offset = std::min(offset, consumed());
    SMG_CHECK_GE(offset, start_);
    const char* at = eback() + (offset - start_);
    std::uint64_t lines = lines_before_, line_begin = line_begin_;
    for (const char* p = eback(); p < at; ++p)
      if (*p == '\n') ++lines, line_begin = start_ + static_cast<std::uint64_t>(p - eback()) + 1;
    return {lines + 1, offset - line_begin + 1};
  }

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    const std::size_t keep = std::min(static_cast<std::size_t>(egptr() - eback()), kKeep);
    char* const leaving = egptr() - keep;  // [eback, leaving) leaves the window: count its lines
    if (const std::ptrdiff_t n = std::count(eback(), leaving, '\n'); n > 0) {
      lines_before_ += static_cast<std::uint64_t>(n);
      const char* last = leaving - 1;
      while (*last != '\n') --last;
      line_begin_ = start_ + static_cast<std::uint64_t>(last - eback()) + 1;
    }
    start_ += static_cast<std::uint64_t>(leaving - eback());
    std::memmove(buffer_.data(), leaving, keep);
    source_.read(buffer_.data() + keep, static_cast<std::streamsize>(kChunk));
    const auto got = static_cast<std::size_t>(source_.gcount());
    if (source_.bad()) throw Error(fmt::format("{}: cannot read the policy file ({})", name_, std::strerror(errno)));
    if (start_ + keep + got > max_bytes_)
      throw Error(
          fmt::format("{}: is longer than {} bytes, far more than a policy of this scenario takes (a few "
                      "hundred bytes per state and action); is it the policy of another scenario?",
                      name_, max_bytes_));
    setg(buffer_.data(), buffer_.data() + keep, buffer_.data() + keep + got);
    return got > 0 ? traits_type::to_int_type(*gptr()) : traits_type::eof();
  }

 private:
  static constexpr std::size_t kChunk = std::size_t{1} << 16, kKeep = 64;
  std::istream& source_;
  const std::string& name_;
  const std::uint64_t max_bytes_;
  std::vector<char> buffer_;
  std::uint64_t start_ = 0;         // input offset of eback()
  std::uint64_t lines_before_ = 0;  // newlines before start_
  std::uint64_t line_begin_ = 0;    // offset of the first byte of the line start_ is on
};

// ---------------------------------------------------------------------------------------------
// Values as read, and today's checks on them.

/// A scalar key's value as read: discarded while the key is absent; a container in a scalar's
/// place is kept as an empty one of its type (its content is skipped).
struct Field {
  Json value = Json(Json::value_t::discarded);
  bool twice = false;
};

/// An array-valued key ("levels", "policy", "states", "actions").
struct ListField {
  bool given = false, array = false, twice = false;
  std::size_t size = 0;
};

std::string child(const std::string& path, const char* key) { return path.empty() ? key : path + "." + key; }

std::string json_type(const Json& v) {
  if (v.is_number_integer()) return "an integer";
  if (v.is_number()) return "a number";
  return std::string(v.is_object() || v.is_array() ? "an " : "a ") + v.type_name();
}

std::string member_count(std::int64_t count) { return count == 1 ? "1 user" : fmt::format("{} users", count); }

/// A nlohmann::json message without its "[json.exception.KIND.N] ... : " prefix.
std::string json_message(const char* what) {
  std::string message = what;
  if (const std::size_t colon = message.find(": ");
      message.starts_with("[json.exception") && colon != std::string::npos)
    message = message.substr(colon + 2);
  return message;
}

// `path` is the enclosing object's path, or a function giving it (built only for a message).
const std::string& path_text(const std::string& path) { return path; }
template <std::invocable Path>
std::string path_text(const Path& path) {
  return path();
}

void require_once(bool twice, const char* key, const std::string& path) {
  if (twice) throw Error(path, fmt::format("has the key \"{}\" twice; a key may be given once", key));
}

template <class Path>
const Json& field(const Field& f, const char* key, const Path& path) {
  if (f.twice) require_once(true, key, path_text(path));
  if (f.value.is_discarded()) throw Error(path_text(path), fmt::format("is missing the key \"{}\"", key));
  return f.value;
}

template <class Path>
std::int64_t integer_field(const Field& f, const char* key, const Path& path) {
  const Json& v = field(f, key, path);
  if (!v.is_number_integer()) [[unlikely]]
    throw Error(child(path_text(path), key), fmt::format("is {}, must be an integer", json_type(v)));
  if (v.is_number_unsigned() &&
      v.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) [[unlikely]]
    throw Error(child(path_text(path), key), fmt::format("value {} is out of range", v.dump()));
  return v.get<std::int64_t>();
}

std::string string_field(const Field& f, const char* key, const std::string& path) {
  const Json& v = field(f, key, path);
  if (!v.is_string()) throw Error(child(path, key), fmt::format("is {}, must be a string", json_type(v)));
  return v.get<std::string>();
}

/// An array-valued key: given once and present (whether it is an array is the caller's check,
/// with its own message).
void require_list(const ListField& f, const char* key, const std::string& path) {
  require_once(f.twice, key, path);
  if (!f.given) throw Error(path, fmt::format("is missing the key \"{}\"", key));
}

// ---------------------------------------------------------------------------------------------
// The handler.

/// The SAX events of a policy file, checked and written into the Policy as they come. Every
/// container opens a frame; a key of an object chooses the slot its value goes to. Problems
/// of the content are noted and raised by result() in today's order (the header, then the
/// entries in order), after the whole input was read as JSON: invalid JSON anywhere is raised
/// at once, as it was when the document was parsed whole before it was checked. After the
/// first problem in an entry's states, later states are only parsed.
class PolicyHandler final : public Json::json_sax_t {
 public:
  PolicyHandler(const StorageGame& game, const CountingInput& input, const std::string& source, std::size_t first,
                std::size_t last)
      : game_(game), input_(input), source_(source), first_(first), last_(last) {
    entries_.reserve(game.classes());
  }

  /// metadata.scenario_sha256 as given ("" if none).
  const std::string& scenario_sha256() const { return scenario_sha256_; }

  // Every problem of the content, in today's order; the policy if there is none.
  Policy result() {
    if (!document_)
      throw Error(fmt::format("is {}, must be an object {{\"format\": \"smg-policy\", ...}}", json_type(top_)));
    check_header(true);
    SMG_CHECK(reading_, "the policy was passed over although the header is valid");
    const bool per_user = version() == 1;
    const char* entry = per_user ? "user" : "class";
    for (std::size_t u = 0; u < entries_.size(); ++u) {
      const EntryRecord& r = entries_[u];
      const std::string upath = fmt::format("policy[{}]", u);
      if (integer_field(per_user ? r.user : r.class_number, entry, upath) != static_cast<std::int64_t>(u + 1))
        throw Error(upath + "." + entry, fmt::format("must be {} ({} in order)", u + 1, entry));
      if (!per_user && integer_field(r.count, "count", upath) != game_.count(u))
        throw Error(upath + ".count", fmt::format("is {}, but class {} of the scenario has {}", r.count.value.dump(),
                                                  u + 1, member_count(game_.count(u))));
      require_list(r.states, "states", upath);
      if (!r.states.array) throw Error(upath + ".states", "must be an array");
      if (problem_ && problem_->entry == u)
        throw Error(problem_->key, problem_->names_entry ? fmt::format("{} for {} {}", problem_->message, entry, u + 1)
                                                         : problem_->message);
    }
    SMG_CHECK(!problem_ && entries_.size() == game_.classes(), "{} entries read of {}", entries_.size(),
              game_.classes());
    return std::move(policy_);
  }

  bool null() override { return scalar(Json(nullptr)); }
  bool boolean(bool v) override { return scalar(Json(v)); }
  bool number_integer(number_integer_t v) override { return scalar(Json(v)); }
  bool number_unsigned(number_unsigned_t v) override { return scalar(Json(v)); }
  bool number_float(number_float_t v, const string_t&) override { return scalar(Json(v)); }
  bool string(string_t& v) override {
    const Slot slot = take_slot();
    if (slot == Slot::ScenarioSha)
      scenario_sha256_ = std::move(v);
    else if (slot != Slot::Skip)
      note(slot, Json(std::move(v)));
    return true;
  }
  bool binary(binary_t& v) override { return scalar(Json::binary(v)); }  // not in JSON text

  bool start_object(std::size_t) override {
    const Slot slot = take_slot();
    switch (slot) {
      case Slot::Root:
        document_ = true;
        return open(Frame::Document);
      case Slot::Metadata:
        return open(Frame::Metadata);
      case Slot::Entry:
        return open(Frame::Entry);
      case Slot::State:
        return open(Frame::State);
      case Slot::Action:
        return open(Frame::Action);
      default:
        note(slot, Json::object());
        return open(Frame::Skip);
    }
  }

  bool start_array(std::size_t) override {
    const Slot slot = take_slot();
    switch (slot) {
      case Slot::Levels:
        header_.levels.given = header_.levels.array = true;
        return open(Frame::Levels);
      case Slot::Policy:
        header_.policy.given = header_.policy.array = true;
        start_policy();
        return open(reading_ ? Frame::Policy : Frame::Skip);
      case Slot::States:
        entries_.back().states.given = entries_.back().states.array = true;
        if (problem_) return open(Frame::Skip);
        states_read_ = true;
        state_number_ = 0;
        return open(Frame::States);
      case Slot::Actions:
        state_.actions.given = state_.actions.array = true;
        return open(Frame::Actions);
      default:
        note(slot, Json::array());
        return open(Frame::Skip);
    }
  }

  bool end_object() override { return close(); }
  bool end_array() override { return close(); }

  bool key(string_t& name) override {
    slot_ = Slot::Skip;
    const auto known = [&](const char* key, auto& f, Slot slot) {
      if (name != key) return false;
      if (given(f))
        f.twice = true;  // the first value stays; the key is refused in result()
      else
        slot_ = slot;
      return true;
    };
    switch (frames_[static_cast<std::size_t>(depth_ - 1)]) {
      case Frame::Document:
        (void)(known("format", header_.format, Slot::Format) || known("version", header_.version, Slot::Version) ||
               known("users", header_.users, Slot::Users) || known("classes", header_.classes, Slot::Classes) ||
               known("stages", header_.stages, Slot::Stages) || known("levels", header_.levels, Slot::Levels) ||
               known("policy", header_.policy, Slot::Policy));
        if (name == "metadata") slot_ = Slot::Metadata;
        break;
      case Frame::Metadata:
        if (name == "scenario_sha256") slot_ = Slot::ScenarioSha;
        break;
      case Frame::Entry: {
        EntryRecord& r = entries_.back();
        (void)(known("class", r.class_number, Slot::EntryClass) || known("user", r.user, Slot::EntryUser) ||
               known("count", r.count, Slot::EntryCount) || known("states", r.states, Slot::States));
        break;
      }
      case Frame::State:
        (void)(known("t", state_.t, Slot::StateT) || known("level", state_.level, Slot::StateLevel) ||
               known("b", state_.b, Slot::StateB) || known("actions", state_.actions, Slot::Actions));
        break;
      case Frame::Action: {
        ActionRecord& a = state_.list.back();
        (void)(known("d", a.d, Slot::ActionD) || known("c", a.c, Slot::ActionC) || known("p", a.p, Slot::ActionP));
        break;
      }
      default:
        break;
    }
    return true;
  }

  bool parse_error(std::size_t position, const std::string& last_token, const Json::exception& e) override {
    if (e.id == 406) {
      // A number beyond the range of a double (out_of_range.406): the literal ends at
      // `position`, and a number has no line break.
      const TextPosition end = input_.position_of(position);
      throw Error(
          fmt::format("{}:{}:{}: the number {} is beyond the range of a double (magnitude at most about 1.8e308)",
                      source_, end.line, end.column - std::min(last_token.size(), end.column - 1), last_token));
    }
    const TextPosition at = input_.position_of(position > 0 ? position - 1 : 0);
    throw Error(fmt::format("{}:{}:{}: not valid JSON: {}", source_, at.line, at.column, json_message(e.what())));
  }

 private:
  // What the open container is.
  std::string scenario_sha256_;
  enum class Frame : std::uint8_t { Skip, Document, Metadata, Levels, Policy, Entry, States, State, Actions, Action };
  // Where a value goes.
  enum class Slot : std::uint8_t {
    Skip,
    Root,
    Metadata,
    ScenarioSha,
    Format,
    Version,
    Users,
    Classes,
    Stages,
    Levels,
    Policy,
    Entry,
    EntryUser,
    EntryClass,
    EntryCount,
    States,
    State,
    StateT,
    StateLevel,
    StateB,
    Actions,
    Action,
    ActionD,
    ActionC,
    ActionP
  };

  struct Header {
    Field format, version, users, classes, stages;
    ListField levels, policy;
  };
  struct EntryRecord {
    Field user, class_number, count;
    ListField states;
  };
  struct ActionRecord {
    Field d, c, p;
  };
  // The state being read: its keys, and its actions until t, level and b are known.
  struct StateRecord {
    Field t, level, b;
    ListField actions;
    std::vector<ActionRecord> list;
  };
  // The first problem in the entries' states, in entry `entry`; `names_entry`: the message
  // ends with "for class 2" (or "for user 2" in version 1, which may come later in the file).
  struct Problem {
    std::size_t entry;
    std::string key, message;
    bool names_entry;
  };

  static bool given(const Field& f) { return !f.value.is_discarded(); }
  static bool given(const ListField& f) { return f.given; }

  std::int64_t version() const { return header_.version.value.get<std::int64_t>(); }

  // The slot of the next value: the key's in an object, the element's in an array.
  Slot take_slot() {
    if (depth_ == 0) return Slot::Root;
    switch (frames_[static_cast<std::size_t>(depth_ - 1)]) {
      case Frame::Document:
      case Frame::Metadata:
      case Frame::Entry:
      case Frame::State:
      case Frame::Action:
        return slot_;
      case Frame::Levels:
        ++header_.levels.size;
        return Slot::Skip;
      case Frame::Policy:
        if (header_.policy.size++ >= game_.classes()) return Slot::Skip;  // refused by check_header
        entries_.emplace_back();
        states_read_ = false;
        return Slot::Entry;
      case Frame::States:
        ++state_number_;
        if (problem_) return Slot::Skip;
        state_.t = state_.level = state_.b = Field{};
        state_.actions = ListField{};
        state_.list.clear();
        return Slot::State;
      case Frame::Actions:
        ++state_.actions.size;
        state_.list.emplace_back();
        return Slot::Action;
      case Frame::Skip:
        break;
    }
    return Slot::Skip;
  }

  bool scalar(Json v) {
    note(take_slot(), std::move(v));
    return true;
  }

  // A scalar, or an empty container standing for one whose content is skipped.
  void note(Slot slot, Json v) {
    switch (slot) {
      case Slot::Root:
        top_ = std::move(v);
        break;
      case Slot::Format:
        header_.format.value = std::move(v);
        break;
      case Slot::Version:
        header_.version.value = std::move(v);
        break;
      case Slot::Users:
        header_.users.value = std::move(v);
        break;
      case Slot::Classes:
        header_.classes.value = std::move(v);
        break;
      case Slot::Stages:
        header_.stages.value = std::move(v);
        break;
      case Slot::Levels:
        header_.levels.given = true;
        break;
      case Slot::Policy:
        header_.policy.given = true;
        break;
      case Slot::EntryUser:
        entries_.back().user.value = std::move(v);
        break;
      case Slot::EntryClass:
        entries_.back().class_number.value = std::move(v);
        break;
      case Slot::EntryCount:
        entries_.back().count.value = std::move(v);
        break;
      case Slot::States:
        entries_.back().states.given = true;
        break;
      case Slot::State:  // not an object: "is missing the key "t""
        read_state();
        break;
      case Slot::StateT:
        state_.t.value = std::move(v);
        break;
      case Slot::StateLevel:
        state_.level.value = std::move(v);
        break;
      case Slot::StateB:
        state_.b.value = std::move(v);
        break;
      case Slot::Actions:
        state_.actions.given = true;
        break;
      case Slot::ActionD:
        state_.list.back().d.value = std::move(v);
        break;
      case Slot::ActionC:
        state_.list.back().c.value = std::move(v);
        break;
      case Slot::ActionP:
        state_.list.back().p.value = std::move(v);
        break;
      case Slot::Entry:   // not an object: its keys are missing (result())
      case Slot::Action:  // not an object: read_state says so
      case Slot::Metadata:
      case Slot::ScenarioSha:  // not a string: no scenario named
      case Slot::Skip:
        break;
    }
  }

  bool open(Frame frame) {
    if (depth_ >= kMaxPolicyDepth) {
      // Where: this bracket, the parser's last byte.
      const TextPosition p = input_.position_of(input_.consumed() - 1);
      throw Error(fmt::format("{}:{}:{}: arrays and objects nest more than {} deep, more than a policy file has (5)",
                              source_, p.line, p.column, kMaxPolicyDepth));
    }
    frames_[static_cast<std::size_t>(depth_++)] = frame;
    return true;
  }

  bool close() {
    const Frame frame = frames_[static_cast<std::size_t>(--depth_)];
    if (frame == Frame::State) read_state();
    if (frame == Frame::Entry && states_read_ && !problem_) check_every_state(entries_.size() - 1);
    return true;
  }

  // Today's header checks, in their order. At the start of "policy" (`complete` false) the
  // keys not read yet are passed over: if a check fails already, the policy is only parsed.
  void check_header(bool complete) const {
    const Header& h = header_;
    const auto known = [&](const Field& f) { return complete || f.twice || given(f); };
    if (known(h.format) && string_field(h.format, "format", "") != "smg-policy")
      throw Error("format", "must be \"smg-policy\" (a policy written by smg learn --out)");
    // Version 1: one entry per user ("user"); version 2: one per class ("class", "count").
    std::int64_t version = 0;
    if (known(h.version)) {
      version = integer_field(h.version, "version", "");
      if (version != 1 && version != 2) throw Error("version", "must be 1 (per user) or 2 (per class)");
    }
    if (known(h.users) && integer_field(h.users, "users", "") != static_cast<std::int64_t>(game_.users()))
      throw Error("users", fmt::format("is {}, but the scenario has {} users", h.users.value.dump(), game_.users()));
    if (version == 1 && game_.classes() != game_.users())
      throw Error("version", fmt::format("1 gives a policy per user, but the scenario's {} users form {} classes of "
                                         "identical users; write the policy per class (version 2, as smg learn does)",
                                         game_.users(), game_.classes()));
    if (version == 2 && known(h.classes) &&
        integer_field(h.classes, "classes", "") != static_cast<std::int64_t>(game_.classes()))
      throw Error("classes", fmt::format("is {}, but the scenario's users form {} classes of identical users",
                                         h.classes.value.dump(), game_.classes()));
    if (known(h.stages) && integer_field(h.stages, "stages", "") != game_.stages())
      throw Error("stages",
                  fmt::format("is {}, but the scenario has {} stages", h.stages.value.dump(), game_.stages()));
    if (complete || h.levels.given || h.levels.twice) {
      require_list(h.levels, "levels", "");
      if (!h.levels.array || h.levels.size != static_cast<std::size_t>(game_.levels()))
        throw Error("levels", fmt::format("must list the scenario's {} renewable levels", game_.levels()));
    }
    if (!complete) return;
    require_list(h.policy, "policy", "");
    if (!h.policy.array || h.policy.size != game_.classes())
      throw Error("policy", fmt::format("must be an array with one entry per {} ({})", version == 1 ? "user" : "class",
                                        game_.classes()));
  }

  // The "policy" array begins: the Policy is allocated, unless the header read so far is wrong.
  void start_policy() {
    try {
      check_header(false);
    } catch (const Error&) {
      return;  // result() says what
    }
    policy_.probability.assign(game_.probabilities_of(first_, last_), 0.0);
    seen_.assign(game_.states(), 0);
    reading_ = true;
  }

  void note_problem(const Error& e, bool names_entry) {
    problem_ = Problem{entries_.size() - 1, e.key(), e.detail(), names_entry};
  }

  // The state just read (state_), checked as today and written into the policy.
  void read_state() {
    if (problem_) return;
    const std::size_t u = entries_.size() - 1;
    const std::size_t j = state_number_ - 1;
    const auto spath = [&] { return fmt::format("policy[{}].states[{}]", u, j); };
    try {
      const std::int64_t t = integer_field(state_.t, "t", spath), l = integer_field(state_.level, "level", spath),
                         b = integer_field(state_.b, "b", spath);
      if (t < 1 || t > game_.stages())
        throw Error(spath() + ".t", fmt::format("is {}, must be in 1..{}", t, game_.stages()));
      if (l < 1 || l > game_.levels())
        throw Error(spath() + ".level", fmt::format("is {}, must be in 1..{}", l, game_.levels()));
      if (b < 0 || b >= game_.storage_levels(u))
        throw Error(spath() + ".b", fmt::format("is {}, must be in 0..{}", b, game_.storage_levels(u) - 1));
      const int ti = static_cast<int>(t - 1), li = static_cast<int>(l - 1), bi = static_cast<int>(b);
      char& mark = seen_[game_.state_index(u, ti, li, bi)];
      if (mark) throw Error(spath(), fmt::format("state (t = {}, level = {}, b = {}) is given twice", t, l, b));
      mark = 1;
      require_list(state_.actions, "actions", spath());
      if (!state_.actions.array) throw Error(spath() + ".actions", "must be an array of {d, c, p}");
      // A class of the window is kept; another's state is checked in a scratch list and dropped.
      double* pi = nullptr;
      if (u >= first_ && u < last_) {
        pi = policy_.probability.data() + (game_.probability_index(u, ti, li, bi) - game_.probabilities_of(0, first_));
      } else {
        scratch_.assign(static_cast<std::size_t>(game_.action_count(u, ti, li, bi)), 0.0);
        pi = scratch_.data();
      }
      double sum = 0;
      for (std::size_t k = 0; k < state_.list.size(); ++k) {
        const ActionRecord& a = state_.list[k];
        const auto apath = [&] { return fmt::format("{}.actions[{}]", spath(), k); };
        const std::int64_t d = integer_field(a.d, "d", apath), c = integer_field(a.c, "c", apath);
        const Json& p = field(a.p, "p", apath);
        if (!p.is_number() || !std::isfinite(p.get<double>()) || p.get<double>() < 0)
          throw Error(apath() + ".p",
                      fmt::format("is {}, must be a finite probability ≥ 0", p.is_number() ? p.dump() : json_type(p)));
        const bool in_range = d >= game_.dmin(u) && d <= game_.dmax(u) && c >= 0 && c <= game_.cmax(u);
        const int index =
            in_range ? find_action(game_, u, ti, li, bi, static_cast<std::int32_t>(d), static_cast<std::int32_t>(c))
                     : -1;
        if (index < 0) {
          note_problem(Error(apath(), fmt::format("action (d = {}, c = {}) is not feasible at b = {}", d, c, b)), true);
          return;
        }
        pi[index] += p.get<double>();
        sum += p.get<double>();
      }
      if (std::abs(sum - 1) > kSumTolerance)
        throw Error(spath() + ".actions", fmt::format("probabilities sum to {:.12g}, must sum to 1 (±1e-9)", sum));
    } catch (const InternalError&) {
      throw;
    } catch (const Error& e) {
      note_problem(e, false);
    }
  }

  // After entry u's states: every state of class u was given.
  void check_every_state(std::size_t u) {
    for (int t = 0; t < game_.stages(); ++t)
      for (int l = 0; l < game_.levels(); ++l)
        for (int b = 0; b < game_.storage_levels(u); ++b)
          if (!seen_[game_.state_index(u, t, l, b)]) {
            note_problem(Error(fmt::format("policy[{}].states", u),
                               fmt::format("state (t = {}, level = {}, b = {}) is missing; a policy must give "
                                           "every state",
                                           t + 1, l + 1, b)),
                         false);
            return;
          }
  }

  const StorageGame& game_;
  const CountingInput& input_;
  const std::string& source_;

  std::array<Frame, kMaxPolicyDepth> frames_{};
  int depth_ = 0;
  Slot slot_ = Slot::Skip;

  bool document_ = false;  // the top level is an object
  Json top_;               // else the top-level value (its type)
  Header header_;
  bool reading_ = false;              // the policy is being written (the header read before "policy" is fine)
  std::vector<EntryRecord> entries_;  // of the first game.classes() entries
  bool states_read_ = false;          // the current entry's states were read
  std::size_t state_number_ = 0;      // states begun in the current "states"
  StateRecord state_;
  std::optional<Problem> problem_;

  std::size_t first_ = 0, last_ = 0;  // the classes kept
  Policy policy_;                      // of the classes [first_, last_), as their window's
  std::vector<double> scratch_;        // one state's actions of a class not kept
  std::vector<char> seen_;             // per state (StorageGame::state_index): given
};

}  // namespace

std::uint64_t max_policy_bytes(const StorageGame& game) {
  // smg learn writes about 85 bytes per action and 60 per state; this allows 50 times that.
  return (std::uint64_t{64} << 20) + 4096 * (static_cast<std::uint64_t>(game.probabilities()) + game.states());
}

Policy read_policy(std::istream& in, const std::string& source, const StorageGame& game, std::string* scenario_sha256) {
  return read_policy(in, source, game, 0, game.classes(), scenario_sha256);
}

Policy read_policy(std::istream& in, const std::string& source, const StorageGame& game, std::size_t first,
                   std::size_t last, std::string* scenario_sha256) {
  SMG_CHECK(first <= last && last <= game.classes(), "classes [{}, {}) of {}", first, last, game.classes());
  const std::size_t kept = game.probabilities_of(first, last);
  require_memory(static_cast<long double>(kept) * sizeof(double) + game.states(),
                 first == 0 && last == game.classes()
                     ? fmt::format("the policy of {} users ({} action probabilities)", game.users(), kept)
                     : fmt::format("the policy of classes {}..{} ({} action probabilities)", first + 1, last, kept),
                 "--policy");
  // An input longer than any policy of the game, however it is spaced, is refused as it is read
  // (an endless stream, such as a FIFO of blanks, would otherwise never end).
  CountingInput input(in, source, max_policy_bytes(game));
  std::istream stream(&input);
  PolicyHandler handler(game, input, source, first, last);
  // Invalid JSON, nesting too deep and unreadable input throw from the handler or the input,
  // with complete messages; the content's problems come from result().
  const bool parsed = Json::sax_parse(stream, &handler);
  SMG_CHECK(parsed, "the policy reader stopped without a message");
  try {
    Policy policy = handler.result();
    if (scenario_sha256) *scenario_sha256 = handler.scenario_sha256();
    return policy;
  } catch (const InternalError&) {
    throw;
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", source, e.what()));
  }
}

}  // namespace smg
