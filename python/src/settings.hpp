#pragma once
// Job settings as Python keyword arguments: one table per settings struct (app/), whose
// keywords are the fields' names in app::FieldStyle::Keyword (app/field_names), so that a
// SettingsError about `iterations` says `iterations=` and the keyword is `iterations`.
// An unknown keyword or a value of the wrong type is a TypeError; a value out of range is
// the settings' own validate() (smg.Error).

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <optional>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "smg/app/field_names.hpp"
#include "smg/app/option_table.hpp"
#include "smg/util/edit_distance.hpp"
#include "smg/util/error.hpp"

namespace smg::python {

namespace py = pybind11;

namespace detail {

template <class T>
struct is_optional : std::false_type {};
template <class T>
struct is_optional<std::optional<T>> : std::true_type {};

template <class T>
inline constexpr bool is_pair_of_numbers = std::is_same_v<T, std::array<double, 2>>;

template <class T>
std::string type_words() {
  if constexpr (is_optional<T>::value)
    return type_words<typename T::value_type>() + " or None";
  else if constexpr (std::is_same_v<T, bool>)
    return "a bool";
  else if constexpr (std::is_integral_v<T>)
    return "an integer";
  else if constexpr (std::is_floating_point_v<T>)
    return "a number";
  else if constexpr (std::is_same_v<T, std::string>)
    return "a string";
  else if constexpr (is_pair_of_numbers<T>)
    return "a pair of numbers (low, high)";
  else
    return "a sequence of numbers";
}

/// `value` as a T; TypeError naming the keyword unless it is one. A negative integer for an
/// unsigned field is out of range: SettingsError (smg.Error), as validate() would say.
template <class T>
T convert(py::handle value, const std::string& field) {
  if constexpr (is_optional<T>::value) {
    if (value.is_none()) return std::nullopt;
    return convert<typename T::value_type>(value, field);
  } else {
    if constexpr (std::is_unsigned_v<T> && !std::is_same_v<T, bool>)
      if (PyLong_Check(value.ptr()) && py::reinterpret_borrow<py::int_>(value) < py::int_(0))
        throw SettingsError(field,
                            fmt::format("value {} is not allowed, must be ≥ 0", py::str(value).cast<std::string>()));
    // Strings are sequences: keep them out of a list of numbers.
    if constexpr (std::is_same_v<T, std::vector<double>> || is_pair_of_numbers<T>)
      if (py::isinstance<py::str>(value) || py::isinstance<py::bytes>(value))
        throw py::type_error(fmt::format("{}: is a string, must be {}",
                                         app::field_name(field, app::FieldStyle::Keyword), type_words<T>()));
    try {
      return value.cast<T>();
    } catch (const py::cast_error&) {
      throw py::type_error(fmt::format("{}: is {}, must be {}", app::field_name(field, app::FieldStyle::Keyword),
                                       py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>(),
                                       type_words<T>()));
    }
  }
}

}  // namespace detail

/// The keyword table of settings struct S.
template <class S>
class SettingsFields {
 public:
  /// Field `field` of S, reached by `member`, a generic lambda `(auto& s) -> auto& { return s.x; }`
  /// (SMG_SETTING below), so that nested fields such as `lower.solver` work too.
  template <class Member>
  SettingsFields& add(const std::string& field, Member member) {
    using T = std::remove_reference_t<decltype(member(std::declval<S&>()))>;
    std::string keyword = app::field_name(field, app::FieldStyle::Keyword);
    keyword.pop_back();  // "iterations=" → "iterations"
    fields_.push_back({std::move(keyword),
                       [member, field](S& s, py::handle v) { member(s) = detail::convert<T>(v, field); },
                       [member](const S& s) { return py::cast(member(const_cast<S&>(s))); }});  // read only
    return *this;
  }

  /// Adds the options of a job's table (app/option_table.hpp) but those named in `except`, each
  /// with its line for the docstring (parameters()): what it does, what it allows, its default.
  SettingsFields& options(const app::OptionTable<S>& table, std::initializer_list<const char*> except = {}) {
    for (const app::OptionRecord<S>& r : table.records()) {
      if (std::find_if(except.begin(), except.end(), [&](const char* k) { return r.name == k; }) != except.end())
        continue;
      std::visit([&](const auto& ref) { add(r.name, ref); }, r.ref);
      fields_.back().doc = fields_.back().keyword + ": " + app::OptionTable<S>::help_text(r);
    }
    return *this;
  }

  /// One line per keyword of a table: "iterations: FP iterations K; ≥ 1; default 1000".
  std::string parameters() const {
    std::string out;
    for (const Field& f : fields_)
      if (!f.doc.empty()) out += "\n  " + f.doc;
    return out.empty() ? out : "\n\nKeywords:" + out;
  }

  /// Adds the fields of `other` after these.
  SettingsFields& append(const SettingsFields& other) {
    fields_.insert(fields_.end(), other.fields_.begin(), other.fields_.end());
    return *this;
  }

  /// Adds the fields of `inner`, a table of the settings struct that `member` reaches in S (a
  /// generic lambda as in add(), e.g. `[](auto& s) -> auto& { return s.learn; }`), except the
  /// keywords in `except`: one table serves a job's settings and another's that nest them.
  template <class Inner, class Member>
  SettingsFields& nest(const SettingsFields<Inner>& inner, Member member,
                       std::initializer_list<const char*> except = {}) {
    for (const auto& f : inner.fields_) {
      if (std::find_if(except.begin(), except.end(), [&](const char* k) { return f.keyword == k; }) != except.end())
        continue;
      fields_.push_back({f.keyword, [member, set = f.set](S& s, py::handle v) { set(member(s), v); },
                         [member, get = f.get](const S& s) { return get(member(s)); }, f.doc});
    }
    return *this;
  }

  /// Settings from `kwargs` on top of S's defaults. `function` names the call in TypeErrors.
  S from_kwargs(const py::kwargs& kwargs, const std::string& function) const {
    S s;
    for (auto&& [key, value] : kwargs) {
      const auto name = py::cast<std::string>(key);
      const Field* f = find(name);
      if (!f)
        throw py::type_error(fmt::format("{}() got an unexpected keyword argument '{}'{}; its settings are {}",
                                         function, name, suggestion(name), keywords()));
      f->set(s, value);
    }
    return s;
  }

  /// "iterations=1000, seed=None, …" with S's defaults, for docstrings.
  std::string signature() const {
    const S defaults{};
    std::string out;
    for (const Field& f : fields_)
      out += (out.empty() ? "" : ", ") + f.keyword + "=" + py::repr(f.get(defaults)).template cast<std::string>();
    return out;
  }

 private:
  template <class>
  friend class SettingsFields;

  struct Field {
    std::string keyword;
    std::function<void(S&, py::handle)> set;
    std::function<py::object(const S&)> get;
    std::string doc = {};  ///< from the options table ("" for a field declared here)
  };

  const Field* find(const std::string& keyword) const {
    for (const Field& f : fields_)
      if (f.keyword == keyword) return &f;
    return nullptr;
  }

  std::string keywords() const {
    std::string out;
    for (const Field& f : fields_) out += (out.empty() ? "" : ", ") + f.keyword + "=";
    return out;
  }

  /// " (did you mean 'x'?)" for a keyword within two edits, else "".
  std::string suggestion(const std::string& name) const {
    for (const Field& f : fields_)
      if (edit_distance(name, f.keyword) <= 2) return fmt::format(" (did you mean '{}'?)", f.keyword);
    return "";
  }

  std::vector<Field> fields_;
};

}  // namespace smg::python

/// `.add("iterations", …)` for the field `iterations` of the settings (`lower.solver` for a
/// nested one: its SettingsError names it "solver", so give the name as the first argument).
#define SMG_SETTING(name, path) \
  add(                          \
      name, [](auto& s) -> auto& { return s.path; })
