#include "smg/app/option_table.hpp"

#include <cmath>

namespace smg::app {

bool NumberRule::allows(double v) const {
  for (const auto& [value, meaning] : special)
    if (v == value) return true;
  if (std::isnan(v)) return false;
  if (min && (min_open ? !(v > *min) : !(v >= *min))) return false;
  if (max && (max_open ? !(v < *max) : !(v <= *max))) return false;
  return true;
}

std::string NumberRule::text() const {
  std::string range;
  if (min && max)
    range = fmt::format("in {}{}, {}{}", min_open ? "(" : "[", detail::number_text(*min), detail::number_text(*max),
                        max_open ? ")" : "]");
  else if (min)
    range = fmt::format("{} {}", min_open ? ">" : "≥", detail::number_text(*min));
  else if (max)
    range = fmt::format("{} {}", max_open ? "<" : "≤", detail::number_text(*max));
  if (range.empty() && special.empty()) return "";
  std::vector<std::string> parts;
  if (!range.empty()) parts.push_back(range_meaning.empty() ? range : range + " (" + range_meaning + ")");
  for (const auto& [value, meaning] : special)
    parts.push_back(meaning.empty() ? detail::number_text(value)
                                    : fmt::format("{} ({})", detail::number_text(value), meaning));
  return or_list(parts);
}

namespace detail {
std::string number_text(double v) { return fmt::format("{}", v); }
}  // namespace detail

}  // namespace smg::app
