#pragma once
// The one table from job settings fields to what a user types: the CLI flag (field
// `max_iterations` is `--max-iterations`) or the Python keyword (`max_iterations=`).
// Messages of SettingsError name their field as the error's key; a message may mention other
// fields as `name` or `name=value` (in backquotes), which describe() renders in the same style.

#include <string>
#include <string_view>

#include "smg/util/error.hpp"

namespace smg::app {

enum class FieldStyle { Flag, Keyword };

/// "max_iterations" → "--max-iterations" (Flag) or "max_iterations=" (Keyword); a field named
/// like a Python reserved word takes a trailing underscore as a keyword ("from" → "from_=").
std::string field_name(std::string_view field, FieldStyle style);

/// `message` with every `name` / `name=value` mention rendered in `style`.
std::string render_fields(std::string_view message, FieldStyle style);

/// The message a user reads: a SettingsError as "<field>: <detail>", any error with its
/// field mentions rendered.
std::string describe(const Error& error, FieldStyle style);

}  // namespace smg::app
