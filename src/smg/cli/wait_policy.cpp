#include "smg/cli/wait_policy.hpp"

#include <unistd.h>

#include <cstdlib>

namespace smg::cli {
namespace {

constexpr const char* kMarker = "SMG_WAIT_POLICY_CHOSEN";

}  // namespace

void choose_wait_policy(char** argv) {
  if (std::getenv(kMarker)) {
    unsetenv(kMarker);
    return;
  }
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return;
  if (setenv("OMP_WAIT_POLICY", "passive", 1) != 0 || setenv(kMarker, "1", 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Not run again: undo, and go on with the default policy of the loaded libgomp.
  unsetenv("OMP_WAIT_POLICY");
  unsetenv(kMarker);
}

}  // namespace smg::cli
