#pragma once
// One declaration per setting (HiGHS's OptionRecord is the model): a job's options table says,
// for every settings field, its name, what it does, its type (from the field), its default
// (the settings struct's own initializer, the one place a default is written), its bounds or
// choices and what its special values mean. From the table come
//   - the CLI's flags and their help with the real defaults (cli/options.hpp),
//   - the Python keywords and their docstrings (python/src/settings.hpp),
//   - the bounds and choices part of validate() and its messages (OptionTable::validate),
//   - the option tables in docs/options.md (options_markdown, checked by a test).
// A field is reached by a generic lambda `[](auto& s) -> auto& { return s.x; }` (SMG_OPTION), so
// that a job's table can nest another's (price nests learn's, with price's own defaults).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include <fmt/format.h>

#include "smg/util/enum_table.hpp"
#include "smg/util/error.hpp"

namespace smg::app {

/// What a number may be: a range (closed or open at each end) and special values outside it,
/// each with its meaning ("0" → "log-spaced").
struct NumberRule {
  std::optional<double> min, max;
  bool min_open = false, max_open = false;
  std::string range_meaning;                            ///< e.g. "every k iterations"; "" none
  std::vector<std::pair<double, std::string>> special;  ///< allowed outside the range
  std::string reason;                                   ///< why the range, appended to the refusal

  /// v ≥ low; v > low; low ≤ v ≤ high with either end open.
  static NumberRule at_least(double low) { return NumberRule{low, std::nullopt, false, false, {}, {}, {}}; }
  static NumberRule above(double low) { return NumberRule{low, std::nullopt, true, false, {}, {}, {}}; }
  static NumberRule in(double low, double high, bool low_open, bool high_open) {
    return NumberRule{low, high, low_open, high_open, {}, {}, {}};
  }
  NumberRule meaning(std::string what) const {
    NumberRule r = *this;
    r.range_meaning = std::move(what);
    return r;
  }
  NumberRule or_value(double value, std::string what) const {
    NumberRule r = *this;
    r.special.emplace_back(value, std::move(what));
    return r;
  }
  NumberRule because(std::string why) const {
    NumberRule r = *this;
    r.reason = std::move(why);
    return r;
  }

  bool allows(double v) const;
  /// "≥ 1 (every k iterations), 0 (log-spaced) or -1 (automatic)"; "" if anything goes.
  std::string text() const;
};

/// A text option's allowed names, each with what it means (in table order).
struct Choice {
  std::string name, meaning;
};

/// How a field is held, as the CLI and Python need to know it.
template <class S>
using OptionRef =
    std::variant<std::function<std::int64_t&(S&)>, std::function<std::uint64_t&(S&)>, std::function<double&(S&)>,
                 std::function<bool&(S&)>, std::function<std::string&(S&)>,
                 std::function<std::optional<std::uint64_t>&(S&)>, std::function<std::optional<std::int64_t>&(S&)>,
                 std::function<std::optional<double>&(S&)>, std::function<std::optional<std::string>&(S&)>,
                 std::function<std::optional<bool>&(S&)>>;

template <class S>
struct OptionRecord {
  std::string name;         ///< the settings field: flag --name-with-dashes, keyword name=
  std::string description;  ///< what it does (no default: the table adds it)
  OptionRef<S> ref;
  NumberRule rule;              ///< numbers
  std::vector<Choice> choices;  ///< text: the allowed names (empty: any text)
  std::string unset;            ///< an optional field's meaning when unset, e.g. "the scenario's [solver] seed"
};

namespace detail {
template <class T>
struct strip_optional {
  using type = T;
};
template <class T>
struct strip_optional<std::optional<T>> {
  using type = T;
};
std::string number_text(double v);
}  // namespace detail

/// The options of settings struct S, in the order of the docs and of --help.
template <class S>
class OptionTable {
 public:
  /// Adds field `name`, reached by `member` (SMG_OPTION). Returns the record to fill in.
  template <class Member>
  OptionTable& add(std::string name, Member member, std::string description, NumberRule rule = {},
                   std::vector<Choice> choices = {}, std::string unset = {}) {
    using T = std::remove_reference_t<decltype(member(std::declval<S&>()))>;
    records_.push_back({std::move(name), std::move(description), std::function<T&(S&)>(member), std::move(rule),
                        std::move(choices), std::move(unset)});
    return *this;
  }

  /// Adds the records of `inner` (a table of the struct that `member` reaches in S), except
  /// the names in `except`: defaults are then S's (price's learn defaults differ from learn's).
  template <class Inner, class Member>
  OptionTable& nest(const OptionTable<Inner>& inner, Member member, const std::vector<std::string>& except = {}) {
    for (const OptionRecord<Inner>& r : inner.records()) {
      if (std::find(except.begin(), except.end(), r.name) != except.end()) continue;
      OptionRecord<S> out{r.name, r.description, {}, r.rule, r.choices, r.unset};
      std::visit(
          [&](const auto& inner_ref) {
            using T = std::remove_reference_t<std::invoke_result_t<decltype(inner_ref), Inner&>>;
            out.ref = std::function<T&(S&)>([member, inner_ref](S& s) -> T& { return inner_ref(member(s)); });
          },
          r.ref);
      records_.push_back(std::move(out));
    }
    return *this;
  }

  const std::vector<OptionRecord<S>>& records() const { return records_; }
  const OptionRecord<S>* find(const std::string& name) const {
    for (const auto& r : records_)
      if (r.name == name) return &r;
    return nullptr;
  }

  /// Throws SettingsError naming the first field of `s` outside its bounds or choices:
  /// "value 0 is not allowed, must be ≥ 1", "\"x\" is not known, must be a or b".
  void validate(const S& s) const {
    for (const OptionRecord<S>& r : records_)
      std::visit([&](const auto& ref) { check(r, ref(const_cast<S&>(s))); }, r.ref);
  }

  /// The value of field `r` in `s` as a user writes it ("1000", "sampled", "true"; "" unset).
  static std::string value_text(const OptionRecord<S>& r, const S& s) {
    return std::visit([&](const auto& ref) { return text_of(ref(const_cast<S&>(s))); }, r.ref);
  }
  /// The default of `r` in words: its value in S{}, or its `unset` meaning.
  static std::string default_text(const OptionRecord<S>& r) {
    const std::string v = value_text(r, S{});
    return v.empty() ? r.unset : v;
  }
  /// What `r` does, with its choices' meanings: "What each iteration plays against: sampled (one
  /// sampled episode per iteration), expected (…)"; `code` puts the names in backquotes.
  static std::string what_text(const OptionRecord<S>& r, bool code = false) {
    std::string out = r.description;
    if (!r.choices.empty()) out += ":";
    for (std::size_t i = 0; i < r.choices.size(); ++i)
      out += fmt::format("{} {}{}{}{}", i == 0 ? "" : ",", code ? "`" : "", r.choices[i].name, code ? "`" : "",
                         r.choices[i].meaning.empty() ? "" : " (" + r.choices[i].meaning + ")");
    return out;
  }
  /// The help of `r` (--help, Python's docstrings): what it does, what it allows unless its
  /// choices said it, and its default.
  static std::string help_text(const OptionRecord<S>& r) {
    std::string help = what_text(r);
    if (const std::string allowed = allowed_text(r); r.choices.empty() && !allowed.empty()) help += "; " + allowed;
    const std::string d = default_text(r);
    return d.empty() ? help : help + "; default " + d;
  }
  /// What `r` allows in words: its rule or its choices ("" if anything of its type).
  static std::string allowed_text(const OptionRecord<S>& r) {
    if (!r.choices.empty()) {
      std::vector<std::string> names;
      for (const Choice& c : r.choices) names.push_back(c.name);
      return or_list(names);
    }
    return r.rule.text();
  }

 private:
  template <class T>
  static std::string text_of(const T& v) {
    if constexpr (std::is_same_v<T, bool>)
      return v ? "true" : "false";
    else if constexpr (std::is_same_v<T, std::string>)
      return v;
    else if constexpr (std::is_same_v<T, double>)
      return detail::number_text(v);
    else if constexpr (std::is_integral_v<T>)
      return std::to_string(v);
    else
      return v ? text_of(*v) : std::string();
  }

  template <class T>
  static void check(const OptionRecord<S>& r, const T& v) {
    if constexpr (std::is_same_v<T, bool>) {
      return;
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (r.choices.empty()) return;
      for (const Choice& c : r.choices)
        if (c.name == v) return;
      throw SettingsError(r.name, fmt::format("\"{}\" is not known, must be {}", v, allowed_text(r)));
    } else if constexpr (std::is_arithmetic_v<T>) {
      if (r.rule.allows(static_cast<double>(v))) return;
      throw SettingsError(r.name, fmt::format("value {} is not allowed, must be {}{}", text_of(v), r.rule.text(),
                                              r.rule.reason.empty() ? "" : "; " + r.rule.reason));
    } else {
      if (v) check(r, *v);
    }
  }

  std::vector<OptionRecord<S>> records_;
};

/// The choices of an enum's table, each with its meaning (`meanings` in table order, or none).
template <class E, std::size_t N>
std::vector<Choice> choices_of(const EnumTable<E, N>& table, const std::vector<std::string>& meanings = {}) {
  std::vector<Choice> out;
  for (std::size_t i = 0; i < N; ++i)
    out.push_back({std::string(table.entries[i].name), i < meanings.size() ? meanings[i] : std::string()});
  return out;
}

/// `[](auto& s) -> auto& { return s.FIELD; }` for OptionTable::add and nest.
#define SMG_OPTION(FIELD) \
  [](auto& s) -> auto& { return s.FIELD; }

/// docs/options.md's generated part: one table per job (its options, defaults, what is allowed).
std::string options_markdown();

}  // namespace smg::app
