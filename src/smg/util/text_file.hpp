#pragma once
// Reading an input file whole, with a size limit checked before (and while) reading, so
// that a huge or endless input (a FIFO, /dev/zero) is refused with a clear message instead
// of exhausting memory.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace smg {

/// The text of `file`. Throws smg::Error "FILE: cannot open the WHAT (reason)" or "FILE: is
/// larger than the limit of N MB for a WHAT".
std::string read_text_file(const std::filesystem::path& file, std::string_view what, std::uint64_t max_bytes);

/// What a text read whole takes once parsed: its text and `parsed_bytes_per_byte` more for each
/// of its bytes (the parsed document at its densest, measured per reader: bench/README.md
/// "Memory of large results"). Checked before the text is read (its size from the filesystem)
/// and before it is parsed.
struct ParseCost {
  std::string_view what;         ///< "scenario file", "CSV file"
  double parsed_bytes_per_byte;  ///< beyond the text itself
  std::string_view advice;       ///< what to change, e.g. "use fewer stages (renewables.forecast)"
};
/// The memory the parse of a text of `bytes` takes by `cost`: `bytes` × (1 + K). A reader whose
/// document stays in memory while it builds from it counts this in the build's own estimate.
long double memory_to_parse(std::uint64_t bytes, const ParseCost& cost);
/// Throws smg::Error "SOURCE: the WHAT of N bytes would take about X GB of memory to parse (its
/// text and about K bytes per byte), more than the Y GB available (the budget's source); ADVICE"
/// when `bytes` × (1 + K) exceeds the memory budget (util/memory_budget.hpp).
void require_memory_to_parse(const std::string& source, std::uint64_t bytes, const ParseCost& cost);
/// The size of `file` from the filesystem, checked by require_memory_to_parse before it is read
/// (nothing when the size is unknown: a FIFO, whose text the parser's caller checks instead).
void require_memory_to_parse(const std::filesystem::path& file, const ParseCost& cost);

/// Throws smg::Error "SOURCE:LINE: is N characters long, more than the limit of M for a WHAT"
/// on the first line longer than `max_line`.
void check_line_lengths(std::string_view text, const std::string& source, std::string_view what, std::size_t max_line);

/// Line and column (1-based) of byte `offset` of `text`.
struct TextPosition {
  std::size_t line = 1, column = 1;
};
TextPosition position_of(std::string_view text, std::size_t offset);

}  // namespace smg
