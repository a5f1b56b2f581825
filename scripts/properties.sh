#!/bin/sh
# The property tests over random scenarios with the long budget: the C++ ones
# (src/smg/storage_game/storage_game_properties_test.cpp: NashConv of the class and per-user
# expansions, energy conservation) on 2000 seeds each (SMG_PROPERTY_CASES; CI runs 40), then
# python/tests/test_properties.py with 2000 fresh random examples per property (the CI budget
# is 50, derandomized).
#   scripts/properties.sh [BUILD_DIR] [pytest args...]
# A failure prints the shrunk scenario (Python; add it as @example) or the seed and the
# scenario's shape (C++; add the seed to kRegressionSeeds).
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
[ $# -gt 0 ] && shift
SMG_PROPERTY_CASES=${SMG_PROPERTY_CASES:-2000} "$build/smg_tests" --gtest_filter='StorageGameProperties.*'
SMG_BUILD_DIR=$build SMG_HYPOTHESIS_PROFILE=long exec /usr/bin/python3 -m pytest -q "$root/python/tests/test_properties.py" "$@"
