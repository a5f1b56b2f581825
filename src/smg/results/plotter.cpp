#include "smg/results/plotter.hpp"

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include <fmt/format.h>

#include "smg/util/error.hpp"

extern char** environ;

namespace smg {

namespace fs = std::filesystem;

fs::path find_plotter(const fs::path& given) {
  std::error_code ec;
  if (!given.empty()) {
    if (!fs::is_regular_file(given, ec))
      throw SettingsError("plotter", fmt::format("the plotting script {} does not exist; give its path, e.g. "
                                                 "/path/to/smg/python/smg/plots.py",
                                                 given.string()));
    return given;
  }
  std::vector<fs::path> candidates;
  // Relative to the running binary: PREFIX/bin/smg → PREFIX/share/smg/plots.py.
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) candidates.push_back(self.parent_path().parent_path() / "share" / "smg" / "plots.py");
#ifdef SMG_PLOTTER_SOURCE
  candidates.emplace_back(SMG_PLOTTER_SOURCE);  // the source tree smg was built from
#endif
  for (const fs::path& c : candidates)
    if (fs::is_regular_file(c, ec)) return c;
  std::string looked;
  for (const fs::path& c : candidates) looked += (looked.empty() ? "" : ", ") + c.string();
  throw SettingsError("plotter", fmt::format("the plotting script plots.py is in none of {}; give its path",
                                             looked.empty() ? std::string("the usual places") : looked));
}

void check_python(const std::string& python) {
  if (python.find('/') != std::string::npos && access(python.c_str(), X_OK) != 0)
    throw SettingsError("python", fmt::format("{} is not an executable Python ({}); install Debian's "
                                              "python3-matplotlib (scripts/setup.sh) or give another",
                                              python, std::strerror(errno)));
}

void run_plotter(const std::string& python, const fs::path& script, const std::vector<std::string>& arguments) {
  std::vector<std::string> words{python, script.string()};
  words.insert(words.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  pid_t pid = 0;
  // The child starts with no signal blocked (the smg CLI blocks SIGINT and SIGTERM in its
  // threads and takes them in one of its own, cli/interrupt), so that ^C stops it too.
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK);
  const int spawned = posix_spawnp(&pid, python.c_str(), nullptr, &attributes, argv.data(), environ);
  posix_spawnattr_destroy(&attributes);
  if (spawned != 0)
    throw SettingsError("python", fmt::format("cannot run {} ({}); install Debian's python3-matplotlib "
                                              "(scripts/setup.sh) or give another",
                                              python, std::strerror(spawned)));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw Error(fmt::format("waiting for the plotting script failed ({})", std::strerror(errno)));
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw Error(fmt::format("the plotting script {} failed ({}); its message is above. index.html was not written",
                            script.string(),
                            WIFEXITED(status) ? fmt::format("exit status {}", WEXITSTATUS(status))
                                              : fmt::format("killed by signal {}", WTERMSIG(status))));
}

}  // namespace smg
