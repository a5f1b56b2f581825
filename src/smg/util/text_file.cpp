#include "smg/util/text_file.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>

#include <fmt/format.h>

#include "smg/util/error.hpp"
#include "smg/util/memory_budget.hpp"

namespace smg {

std::string read_text_file(const std::filesystem::path& file, std::string_view what, std::uint64_t max_bytes) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open the {} ({})", file.string(), what, std::strerror(errno)));
  auto too_large = [&] {
    return Error(fmt::format("{}: is larger than the limit of {} MB for a {}", file.string(), max_bytes >> 20, what));
  };
  std::error_code ec;
  if (const auto size = std::filesystem::file_size(file, ec); !ec && size > max_bytes) throw too_large();
  std::string text;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes) throw too_large();
  }
  if (in.bad()) throw Error(fmt::format("{}: cannot read the {} ({})", file.string(), what, std::strerror(errno)));
  return text;
}

long double memory_to_parse(std::uint64_t bytes, const ParseCost& cost) {
  return static_cast<long double>(bytes) * (1 + static_cast<long double>(cost.parsed_bytes_per_byte));
}

void require_memory_to_parse(const std::string& source, std::uint64_t bytes, const ParseCost& cost) {
  const long double need = memory_to_parse(bytes, cost);
  const MemoryBudget budget = memory_budget();
  if (need <= static_cast<long double>(budget.bytes)) return;
  throw Error(
      fmt::format("{}: the {} of {} bytes would take about {:.3g} GB of memory to parse (its text and about "
                  "{:g} bytes per byte), more than the {:.3g} GB available ({}); {}",
                  source, cost.what, bytes, static_cast<double>(need / 1e9), cost.parsed_bytes_per_byte,
                  static_cast<double>(budget.bytes) / 1e9, budget.source, cost.advice));
}

void require_memory_to_parse(const std::filesystem::path& file, const ParseCost& cost) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (!ec) require_memory_to_parse(file.string(), size, cost);
}

void check_line_lengths(std::string_view text, const std::string& source, std::string_view what, std::size_t max_line) {
  std::size_t line = 1, start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    if (end - start > max_line)
      throw Error(fmt::format("{}:{}: the line is {} characters long, more than the limit of {} for a {}", source, line,
                              end - start, max_line, what));
    start = end + 1;
    ++line;
  }
}

TextPosition position_of(std::string_view text, std::size_t offset) {
  TextPosition p;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i)
    if (text[i] == '\n')
      ++p.line, p.column = 1;
    else
      ++p.column;
  return p;
}

}  // namespace smg
