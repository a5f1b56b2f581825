#include "smg/app/field_names.hpp"

#include <algorithm>
#include <utility>

namespace smg::app {
namespace {

/// Fields whose flag is not their name with dashes (the flag carries two fields).
constexpr std::pair<std::string_view, std::string_view> kFlagExceptions[] = {
    {"theta_stage", "--theta-stage"},
    {"theta_omega", "--theta-stage"},
};

/// Python's reserved words: a field with such a name is the keyword `name_` (PEP 8), e.g. `from_=`.
constexpr std::string_view kPythonReserved[] = {
    "and",      "as",     "assert",  "async", "await", "break",  "class", "continue", "def",  "del",  "elif",
    "else",     "except", "finally", "for",   "from",  "global", "if",    "import",   "in",   "is",   "lambda",
    "nonlocal", "not",    "or",      "pass",  "raise", "return", "try",   "while",    "with", "yield"};

bool is_field_char(char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'; }

}  // namespace

std::string field_name(std::string_view field, FieldStyle style) {
  const std::string base(field.substr(0, field.find('[')));  // "levels[1]" is the field "levels"
  if (style == FieldStyle::Keyword)
    return std::find(std::begin(kPythonReserved), std::end(kPythonReserved), base) != std::end(kPythonReserved)
               ? base + "_="
               : base + "=";
  for (const auto& [name, flag] : kFlagExceptions)
    if (name == base) return std::string(flag);
  std::string flag = "--" + base;
  std::replace(flag.begin(), flag.end(), '_', '-');
  return flag;
}

std::string render_fields(std::string_view message, FieldStyle style) {
  std::string out;
  std::size_t i = 0;
  while (i < message.size()) {
    const std::size_t open = message.find('`', i);
    const std::size_t close = open == std::string_view::npos ? open : message.find('`', open + 1);
    if (close == std::string_view::npos) break;
    const std::string_view inner = message.substr(open + 1, close - open - 1);
    const std::size_t eq = inner.find('=');
    const std::string_view name = inner.substr(0, eq);
    const bool field = !name.empty() && std::all_of(name.begin(), name.end(), is_field_char);
    out += message.substr(i, open - i);
    if (!field) {
      out += message.substr(open, close - open + 1);
    } else if (eq == std::string_view::npos) {
      std::string n = field_name(name, style);
      if (style == FieldStyle::Keyword) n.pop_back();  // a mention, not an assignment
      out += n;
    } else {
      const std::string_view value = inner.substr(eq + 1);
      out += style == FieldStyle::Flag ? field_name(name, style) + " " + std::string(value)
                                       : field_name(name, style) + "\"" + std::string(value) + "\"";
    }
    i = close + 1;
  }
  out += message.substr(i);
  return out;
}

std::string describe(const Error& error, FieldStyle style) {
  if (dynamic_cast<const SettingsError*>(&error) && !error.key().empty())
    return field_name(error.key(), style) + ": " + render_fields(error.detail(), style);
  return render_fields(error.what(), style);
}

}  // namespace smg::app
