#pragma once
// The figures of `smg report` are drawn by smg's plotting script (python/smg/plots.py), run by
// a Python 3 with matplotlib. The script is found next to the smg binary wherever the binary
// is (installed: PREFIX/bin/smg → PREFIX/share/smg/plots.py), else in the source tree smg
// was built from.

#include <filesystem>
#include <string>
#include <vector>

namespace smg {

/// `given` if not empty (it must exist), else the installed or source-tree script. Throws
/// smg::SettingsError naming the field "plotter" when there is none.
std::filesystem::path find_plotter(const std::filesystem::path& given = {});

/// Throws smg::SettingsError naming "python" if `python` is a path that is not executable.
void check_python(const std::string& python);

/// Runs `python script ARGS`, its stdout and stderr going to ours. Throws smg::Error unless it
/// exits 0.
void run_plotter(const std::string& python, const std::filesystem::path& script,
                 const std::vector<std::string>& arguments);

}  // namespace smg
