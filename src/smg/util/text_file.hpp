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

/// Throws smg::Error "SOURCE:LINE: is N characters long, more than the limit of M for a WHAT"
/// on the first line longer than `max_line`.
void check_line_lengths(std::string_view text, const std::string& source, std::string_view what, std::size_t max_line);

/// Line and column (1-based) of byte `offset` of `text`.
struct TextPosition {
  std::size_t line = 1, column = 1;
};
TextPosition position_of(std::string_view text, std::size_t offset);

}  // namespace smg
