#pragma once
// Outputs appear whole or not at all.
//   a file       is written to a temporary file beside it and renamed over it;
//   a directory  (--out DIR) is written as a temporary sibling directory, which commit()
//                swaps in place of DIR (renameat2 RENAME_EXCHANGE, then the old one is
//                removed), so no file of an earlier run stays beside a new result, and a
//                run that fails or is killed leaves the old DIR as it was.
// Every temporary path is registered while it exists, so that an interrupted run can
// remove them (remove_temporary_outputs, called by the CLI's signal handling).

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

/// An output directory written whole: files go to path() (a temporary sibling of the
/// target); commit() puts it in place of the target. Destroyed uncommitted, it removes the
/// temporary directory and leaves the target untouched.
class OutputDirectory {
 public:
  /// Creates the temporary directory (and the target's parents). Throws smg::Error if the
  /// target exists and is not a directory, or nothing can be created there.
  explicit OutputDirectory(std::filesystem::path target);
  ~OutputDirectory();
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;

  /// Where to write now.
  const std::filesystem::path& path() const { return staging_; }
  const std::filesystem::path& target() const { return target_; }
  /// Replaces the target by what was written. Throws smg::Error naming the target.
  void commit();

 private:
  std::filesystem::path target_, staging_;
  bool committed_ = false;
};

/// Removes every registered temporary file and directory, and keeps any from being moved
/// into place afterwards: for an interrupted run, right before it exits (the CLI's signal
/// handling; tested through it).
void remove_temporary_outputs() noexcept;

}  // namespace smg
