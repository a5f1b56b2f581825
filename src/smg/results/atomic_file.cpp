#include "smg/results/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <set>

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
    if (pid > 0 && pid != getpid() && kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      std::error_code ignored;
      fs::remove_all(entry.path(), ignored);
    }
  }
}

/// Renames `from` to `to` and forgets `from`, as one step for remove_temporary_outputs.
std::error_code rename_and_forget(const fs::path& from, const fs::path& to) {
  const std::lock_guard<std::mutex> lock(registry_mutex());
  std::error_code ec;
  fs::rename(from, to, ec);
  if (!ec) registry().erase(from);
  return ec;
}

}  // namespace

void write_file_atomically(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  const fs::path tmp = temporary_sibling(path);
  remember(tmp);
  try {
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) throw Error(fmt::format("{}: cannot write ({})", path.string(), std::strerror(errno)));
      write(out);
      out.flush();
      if (!out) throw Error(fmt::format("{}: writing failed ({})", path.string(), std::strerror(errno)));
    }
    if (const std::error_code ec = rename_and_forget(tmp, path))
      throw Error(fmt::format("{}: cannot move the finished file into place ({})", path.string(), ec.message()));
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

OutputDirectory::OutputDirectory(fs::path target) : target_(std::move(target)) {
  if (target_.filename().empty()) target_ = target_.parent_path();  // "out/" is "out"
  std::error_code ec;
  if (fs::exists(target_, ec) && !fs::is_directory(target_, ec))
    throw Error(fmt::format("{}: exists and is not a directory; --out needs a directory", target_.string()));
  if (!target_.parent_path().empty()) ensure_directory(target_.parent_path());
  remove_stale_siblings(target_);
  staging_ = temporary_sibling(target_);
  remember(staging_);
  if (!fs::create_directory(staging_, ec) || ec) {
    forget(staging_);
    throw Error(
        fmt::format("{}: cannot create the output directory ({})", target_.string(), ec ? ec.message() : "it exists"));
  }
}

OutputDirectory::~OutputDirectory() {
  if (committed_) return;
  std::error_code ignored;
  fs::remove_all(staging_, ignored);
  forget(staging_);
}

void OutputDirectory::commit() {
  // The new directory takes the old one's place in one step; the old one, now at the
  // temporary name, is removed afterwards.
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
  std::error_code ec;
  fs::remove_all(staging_, ec);
  forget(staging_);
  committed_ = true;
  if (ec)
    throw Error(fmt::format("{}: the new results are in place, but the old ones could not be removed from {} ({})",
                            target_.string(), staging_.string(), ec.message()));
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
