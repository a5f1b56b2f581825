#pragma once
// Scenario files (TOML, docs/model.md 5.1). Every key is checked: an unknown key, a wrong type or
// an invalid value is an smg::Error whose message names the file, the line and the key,
// what is wrong and what would be right. docs/scenario-format.md describes the format.

#include <filesystem>
#include <string>
#include <string_view>

#include "smg/model/scenario.hpp"

namespace smg {

/// Reads, validates and builds the scenario in `file` (its SHA-256 in source_sha256).
Scenario load_scenario(const std::filesystem::path& file);
/// The same from text; `source` names it in messages.
Scenario parse_scenario(std::string_view text, const std::string& source);

}  // namespace smg
