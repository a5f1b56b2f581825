#pragma once
// One table per enum (name ↔ value), serving parsing, printing, messages and the CLI's and
// Python's choices, so that no enum spells its names twice:
//
//   inline constexpr EnumTable<FictitiousPlayVariant, 2> kFictitiousPlayVariants{
//       {{{FictitiousPlayVariant::Sampled, "sampled"}, {FictitiousPlayVariant::Expected, "expected"}}}};
//   kFictitiousPlayVariants.parse("sampled", "variant");   // FictitiousPlayVariant::Sampled
//   kFictitiousPlayVariants.name(FictitiousPlayVariant::Expected);  // "expected"
//   kFictitiousPlayVariants.choices();  // "sampled or expected"

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "smg/util/error.hpp"

namespace smg {

/// "a", "a or b", "a, b or c": how messages and help list alternatives.
inline std::string or_list(const std::vector<std::string>& words) {
  std::string out;
  for (std::size_t i = 0; i < words.size(); ++i)
    out += (i == 0 ? "" : i + 1 == words.size() ? " or " : ", ") + words[i];
  return out;
}

template <class E>
struct EnumName {
  E value;
  std::string_view name;
};

template <class E, std::size_t N>
struct EnumTable {
  std::array<EnumName<E>, N> entries;

  /// The value named `text`; throws SettingsError(field, "\"x\" is not known, must be a, b or c").
  E parse(std::string_view text, const std::string& field) const {
    for (const auto& e : entries)
      if (e.name == text) return e.value;
    throw SettingsError(field, fmt::format("\"{}\" is not known, must be {}", text, choices()));
  }
  /// Whether `text` names a value.
  bool contains(std::string_view text) const {
    for (const auto& e : entries)
      if (e.name == text) return true;
    return false;
  }
  std::string_view name(E value) const {
    for (const auto& e : entries)
      if (e.value == value) return e.name;
    SMG_CHECK(false, "enum value {} has no name", static_cast<long long>(value));
    return {};
  }
  /// The names in table order.
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& e : entries) out.emplace_back(e.name);
    return out;
  }
  /// "a, b or c".
  std::string choices() const { return or_list(names()); }
};

}  // namespace smg
