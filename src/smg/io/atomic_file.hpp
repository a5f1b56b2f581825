#pragma once
// Outputs appear whole or not at all: each file is written to a temporary file beside
// its target and renamed over it.

#include <filesystem>
#include <functional>
#include <ostream>
#include <string_view>

namespace smg {

/// Writes `content` to `path` atomically. Throws smg::Error naming the path on failure.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);
/// Streams into a temporary file beside `path`, then renames it to `path`.
void write_file_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write);

/// Creates `dir` (and parents) if needed; throws smg::Error naming it if impossible.
void ensure_directory(const std::filesystem::path& dir);

}  // namespace smg
