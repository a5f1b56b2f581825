#pragma once
// smg's version: the project version and the git revision it was built from.

#include <string>

namespace smg {

/// "0.1.0" (CMake's project version).
std::string version();
/// "0.1.0 (git 1a2b3c4)", or "0.1.0" when built outside a git checkout.
std::string version_string();

}  // namespace smg
