#!/bin/sh
# The property tests over random scenarios (python/tests/test_properties.py) with the long
# budget: 2000 fresh random examples per property (the CI budget is 50, derandomized).
#   scripts/properties.sh [BUILD_DIR] [pytest args...]
# A failure prints the shrunk scenario; add it to the test as a regression case (@example).
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
[ $# -gt 0 ] && shift
SMG_BUILD_DIR=$build SMG_HYPOTHESIS_PROFILE=long exec /usr/bin/python3 -m pytest -q "$root/python/tests/test_properties.py" "$@"
