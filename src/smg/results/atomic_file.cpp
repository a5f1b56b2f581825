#include "smg/results/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cinttypes>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <vector>

#include "smg/util/error.hpp"

namespace smg {
namespace {

namespace fs = std::filesystem;

/// Temporary outputs that exist now; the mutex also makes "rename into place, then forget"
/// one step as far as remove_temporary_outputs is concerned.
std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}
std::set<fs::path>& registry() {
  static std::set<fs::path> paths;
  return paths;
}

/// The --out directories being written: temporary directory → target, so that a message on a
/// file in one names the file as the user will find it ("out/summary.json"), not the hidden
/// temporary path. Guarded by registry_mutex.
std::map<fs::path, fs::path>& staged_targets() {
  static std::map<fs::path, fs::path> targets;
  return targets;
}

/// `path` as a message shows it: inside a temporary --out directory, at its target's place.
std::string shown(const fs::path& path) {
  const std::lock_guard<std::mutex> lock(registry_mutex());
  for (const auto& [staging, target] : staged_targets()) {
    const auto [end, rest] = std::mismatch(staging.begin(), staging.end(), path.begin(), path.end());
    if (end != staging.end()) continue;
    fs::path out = target;
    for (auto it = rest; it != path.end(); ++it) out /= *it;
    return out.string();
  }
  return path.string();
}

/// A fresh name beside `target`: ".NAME.PID.N.tmp".
fs::path temporary_sibling(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  const fs::path name = target.filename().empty() ? target.parent_path().filename() : target.filename();
  return target.parent_path() / fmt::format(".{}.{}.{}.tmp", name.string(), getpid(), counter++);
}

void forget(const fs::path& p) {
  const std::lock_guard<std::mutex> lock(registry_mutex());
  registry().erase(p);
}

void remember(const fs::path& p) {
  const std::lock_guard<std::mutex> lock(registry_mutex());
  registry().insert(p);
}

/// Renames `from` to `to` and forgets `from`, as one step for remove_temporary_outputs.
std::error_code rename_and_forget(const fs::path& from, const fs::path& to) {
  const std::lock_guard<std::mutex> lock(registry_mutex());
  std::error_code ec;
  fs::rename(from, to, ec);
  if (!ec) registry().erase(from);
  return ec;
}

constexpr std::string_view kMarkerHeader = "smg output directory: replaced whole by a later run with this --out";

/// A normalised --out target: "out/" and "out/." are "out".
fs::path normalised(const fs::path& target) {
  fs::path t = target.lexically_normal();
  if (t.filename().empty() && t.has_parent_path()) t = t.parent_path();
  return t;
}

/// What a manifest lists: relative path → size (nullopt: a directory). nullopt if `dir`
/// holds no manifest smg wrote.
using Manifest = std::map<std::string, std::optional<std::uintmax_t>>;
std::optional<Manifest> read_manifest(const fs::path& dir) {
  std::ifstream in(dir / kOutputMarker, std::ios::binary);
  std::string line;
  if (!in || !std::getline(in, line) || line != kMarkerHeader) return std::nullopt;
  Manifest m;
  while (std::getline(in, line)) {
    const std::size_t a = line.find('\t'), b = a == std::string::npos ? a : line.find('\t', a + 1);
    if (b == std::string::npos) return std::nullopt;
    const std::string kind = line.substr(0, a), size = line.substr(a + 1, b - a - 1), path = line.substr(b + 1);
    if (kind == "dir")
      m[path] = std::nullopt;
    else if (kind == "file")
      m[path] = std::strtoumax(size.c_str(), nullptr, 10);
    else
      return std::nullopt;
  }
  return m;
}

/// The manifest of what `dir` holds now.
std::string manifest_of(const fs::path& dir) {
  std::map<std::string, std::string> lines;  // sorted: the same outputs give the same bytes
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).generic_string();
    if (rel == kOutputMarker) continue;
    if (e.is_directory())
      lines[rel] = "dir\t-\t" + rel;
    else
      lines[rel] = fmt::format("file\t{}\t{}", e.file_size(), rel);
  }
  std::string out(kMarkerHeader);
  out += '\n';
  for (const auto& [rel, line] : lines) out += line + '\n';
  return out;
}

/// Up to `limit` entries of `dir` that its manifest does not list (or lists with another
/// size or kind), each named relative to `dir`.
std::vector<std::string> foreign_entries(const fs::path& dir, std::size_t limit) {
  const std::optional<Manifest> manifest = read_manifest(dir);
  std::vector<std::string> out;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const std::string rel = fs::relative(it->path(), dir).generic_string();
    if (rel == kOutputMarker && manifest) continue;
    const auto listed = manifest ? manifest->find(rel) : Manifest::const_iterator{};
    std::string why;
    if (!manifest || listed == manifest->end())
      why = rel;
    else if (it->is_symlink() || it->is_directory() != !listed->second.has_value())
      why = rel + " (another kind than smg wrote)";
    else if (listed->second && it->file_size() != *listed->second)
      why = rel + " (changed since smg wrote it)";
    if (why.empty()) continue;
    out.push_back(why);
    if (it->is_directory() && !it->is_symlink()) it.disable_recursion_pending();
    if (out.size() == limit) break;
  }
  std::sort(out.begin(), out.end());
  if (ec) out.push_back(fmt::format("(cannot list it: {})", ec.message()));
  return out;
}

/// Removes what `dir`'s manifest lists (deepest first), the manifest and `dir` itself if it
/// is then empty. Returns false if something smg did not write stays.
bool remove_listed(const fs::path& dir) {
  std::error_code ec;
  if (const std::optional<Manifest> manifest = read_manifest(dir)) {
    // In reverse order a folder's entries come before the folder, which fs::remove removes
    // only once empty.
    for (auto it = manifest->rbegin(); it != manifest->rend(); ++it) fs::remove(dir / it->first, ec);
    fs::remove(dir / kOutputMarker, ec);
  }
  return fs::remove(dir, ec) && !ec;
}

/// Creates the manifest of an output directory while it is being written (it lists nothing
/// yet), so that a killed run's temporary directory can be told from anything else.
void write_marker(const fs::path& dir) {
  std::ofstream out(dir / kOutputMarker, std::ios::binary | std::ios::trunc);
  out << kMarkerHeader << '\n';
  if (!out) throw Error(fmt::format("{}: cannot write ({})", (dir / kOutputMarker).string(), std::strerror(errno)));
}

/// Removes the temporary siblings of `target` left by runs that were killed (SIGKILL, power
/// loss): ".NAME.PID.N.tmp" whose process no longer exists.
void remove_stale_siblings(const fs::path& target) {
  const std::string prefix = "." + target.filename().string() + ".";
  std::error_code ec;
  for (const fs::directory_entry& entry :
       fs::directory_iterator(target.parent_path().empty() ? "." : target.parent_path(), ec)) {
    const std::string name = entry.path().filename().string();
    if (!name.starts_with(prefix) || !name.ends_with(".tmp")) continue;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    // Only a directory with smg's manifest: nothing else is smg's to remove.
    if (!entry.is_directory() || entry.is_symlink() || !read_manifest(entry.path())) continue;
    if (pid > 0 && pid != getpid() && kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      std::error_code ignored;
      fs::remove_all(entry.path(), ignored);
    }
  }
}

}  // namespace

void check_output_directory(const fs::path& given) {
  const fs::path target = normalised(given);
  std::error_code ec;
  if (!fs::exists(target, ec)) return;
  if (!fs::is_directory(target, ec))
    throw Error(fmt::format("{}: exists and is not a directory; --out needs a directory", target.string()));
  const fs::path here = fs::weakly_canonical(fs::current_path(ec), ec), there = fs::weakly_canonical(target, ec);
  if (!ec) {
    const auto [end, rest] = std::mismatch(there.begin(), there.end(), here.begin(), here.end());
    if (end == there.end())
      throw Error(
          fmt::format("{}: is the current directory{}; --out DIR is replaced whole by the results, so it "
                      "must be a new, empty or earlier smg output directory: choose another, e.g. --out "
                      "results",
                      given.string(), there == here ? "" : " or holds it"));
  }
  const std::vector<std::string> foreign = foreign_entries(target, 3);
  if (foreign.empty()) return;
  std::string list;
  for (const std::string& f : foreign) list += (list.empty() ? "" : ", ") + f;
  throw Error(fmt::format(
      "{}: holds what smg did not write ({}{}); --out DIR is replaced whole by the results, so it must be a new "
      "directory, an empty one or an earlier smg output (with its {} manifest): choose another, e.g. --out {}, "
      "or move those files away",
      given.string(), list, foreign.size() == 3 ? ", …" : "", kOutputMarker, (target / "results").string()));
}

void check_output_file(const fs::path& file, const fs::path& input) {
  std::error_code ec;
  if (fs::is_directory(file, ec))
    throw Error(fmt::format("{}: is a directory; the output is one file: give its name, e.g. {}", file.string(),
                            (file / "chain.toml").string()));
  if (!input.empty() && fs::equivalent(file, input, ec) && !ec)
    throw Error(fmt::format("{}: is the input file {}; writing the output there would replace it: give another file",
                            file.string(), input.string()));
}

void write_file_atomically(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  const fs::path tmp = temporary_sibling(path);
  remember(tmp);
  try {
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) throw Error(fmt::format("{}: cannot write ({})", shown(path), std::strerror(errno)));
      write(out);
      out.flush();
      if (!out) throw Error(fmt::format("{}: writing failed ({})", shown(path), std::strerror(errno)));
    }
    if (const std::error_code ec = rename_and_forget(tmp, path))
      throw Error(fmt::format("{}: cannot move the finished file into place ({})", shown(path), ec.message()));
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    forget(tmp);
    throw;
  }
}

void write_file_atomically(const fs::path& path, std::string_view content) {
  write_file_atomically(
      path, [&](std::ostream& out) { out.write(content.data(), static_cast<std::streamsize>(content.size())); });
}

void ensure_directory(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw Error(fmt::format("{}: cannot create the output directory ({})", dir.string(),
                            ec ? ec.message() : "not a directory"));
}

OutputDirectory::OutputDirectory(fs::path target) : target_(normalised(target)) {
  check_output_directory(target_);
  std::error_code ec;
  if (!target_.parent_path().empty()) ensure_directory(target_.parent_path());
  remove_stale_siblings(target_);
  staging_ = temporary_sibling(target_);
  remember(staging_);
  if (!fs::create_directory(staging_, ec) || ec) {
    forget(staging_);
    throw Error(
        fmt::format("{}: cannot create the output directory ({})", target_.string(), ec ? ec.message() : "it exists"));
  }
  try {
    write_marker(staging_);
  } catch (...) {
    fs::remove_all(staging_, ec);
    forget(staging_);
    throw;
  }
  const std::lock_guard<std::mutex> lock(registry_mutex());
  staged_targets()[staging_] = target_;
}

OutputDirectory::~OutputDirectory() {
  {
    const std::lock_guard<std::mutex> lock(registry_mutex());
    staged_targets().erase(staging_);
  }
  if (committed_) return;
  std::error_code ignored;
  fs::remove_all(staging_, ignored);
  forget(staging_);
}

void OutputDirectory::commit() {
  // The new directory takes the old one's place in one step; the old one, now at the
  // temporary name, is removed afterwards, entry by entry as its manifest lists them.
  write_file_atomically(staging_ / kOutputMarker, manifest_of(staging_));
  check_output_directory(target_);  // again: something may have been put there during the run
  {
    const std::lock_guard<std::mutex> lock(registry_mutex());
    if (renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) != 0) {
      const int exchange_error = errno;
      std::error_code ec;
      if (exchange_error == ENOENT && !fs::exists(target_, ec)) {
        fs::rename(staging_, target_, ec);  // no old directory: a plain rename
        if (ec)
          throw Error(
              fmt::format("{}: cannot move the finished results into place ({})", target_.string(), ec.message()));
        registry().erase(staging_);
        committed_ = true;
        return;
      }
      throw Error(fmt::format("{}: cannot replace the old results by the new ones ({})", target_.string(),
                              std::strerror(exchange_error)));
    }
  }
  // staging_ now holds the old results (still registered: an interrupt removes them too).
  const bool removed = remove_listed(staging_);
  forget(staging_);
  committed_ = true;
  if (!removed)
    throw Error(
        fmt::format("{}: the new results are in place, but the old ones stay in {}: it holds what smg did "
                    "not write, which smg does not remove",
                    target_.string(), staging_.string()));
}

void remove_temporary_outputs() noexcept {
  // Held only for a rename or a set update elsewhere; the caller exits while holding it, so
  // no temporary path is moved into place or forgotten after this.
  registry_mutex().lock();
  for (const fs::path& p : registry()) {
    std::error_code ignored;
    fs::remove_all(p, ignored);
  }
}

}  // namespace smg
