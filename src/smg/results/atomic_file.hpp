#pragma once
// Outputs appear whole or not at all.
//   a file       is written to a temporary file beside it and renamed over it;
//   a directory  (--out DIR) is written as a temporary sibling directory, which commit()
//                swaps in place of DIR (renameat2 RENAME_EXCHANGE, then the old one is
//                removed), so no file of an earlier run stays beside a new result, and a
//                run that fails or is killed leaves the old DIR as it was.
// Every output directory holds a manifest, kOutputMarker, listing what smg wrote there. An
// existing DIR is replaced only when it is new, empty or holds nothing but what its manifest
// lists (smg's own earlier output, unchanged in size); otherwise it is refused before
// anything is written, so that no file smg did not write is ever removed.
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

/// The manifest in every output directory: its first line, then one line per entry smg wrote
/// ("file<TAB>SIZE<TAB>PATH" or "dir<TAB>-<TAB>PATH", PATH relative with '/').
inline constexpr const char* kOutputMarker = ".smg-output";

/// Throws smg::Error naming `target` if `--out target` must not be replaced: it is not a
/// directory, it is (or holds) the current directory, or it holds something its manifest
/// does not list (naming up to three such entries). A missing target is fine. The CLI calls
/// this before a run starts; OutputDirectory calls it again when it is created and before
/// commit().
void check_output_directory(const std::filesystem::path& target);

/// Throws smg::Error naming `file` if an output file (`smg chain estimate --out FILE`) must not
/// be written there: it is a directory, or it is `input`, the file the output is computed from,
/// which writing would replace (issue 25.1: `--csv pv.csv --out pv.csv` replaced the measured
/// data by the estimate). Any other file is replaced, as an output file is. A missing one is fine.
void check_output_file(const std::filesystem::path& file, const std::filesystem::path& input);

/// An output directory written whole: files go to path() (a temporary sibling of the
/// target); commit() puts it in place of the target. Destroyed uncommitted, it removes the
/// temporary directory and leaves the target untouched.
class OutputDirectory {
 public:
  /// Creates the temporary directory (and the target's parents). Throws smg::Error if the
  /// target may not be replaced (check_output_directory), or nothing can be created there.
  explicit OutputDirectory(std::filesystem::path target);
  ~OutputDirectory();
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;

  /// Where to write now.
  const std::filesystem::path& path() const { return staging_; }
  const std::filesystem::path& target() const { return target_; }
  /// Writes the manifest and replaces the target by what was written; the earlier target is
  /// removed entry by entry as its manifest lists them. Throws smg::Error naming the target.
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
