#!/usr/bin/env bash
# cmake --install into a scratch prefix, then: a consumer project finds the library with
# find_package(smg) and solves Example 3 + 4; the installed binary, moved elsewhere with its
# prefix, still finds its plotting script. Usage: check_install.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1 build=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$src/tests/install/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/consumer" >/dev/null
out=$("$work/consumer/consumer" "$src/scenarios/example2_50_users.toml")
echo "$out"
grep -q "U = 356.044426, NE gap = 0" <<<"$out"
# Relocate the whole prefix; the binary finds share/smg/plots.py beside itself.
mv "$work/prefix" "$work/moved"
"$work/moved/bin/smg" --version
test -f "$work/moved/share/smg/plots.py"
"$work/moved/bin/smg" report "$src/scenarios/example2_50_users.toml" --out "$work/report" --quiet --fip-max-users 0 >/dev/null
test -f "$work/report/index.html"
test -f "$work/moved/include/smg/app/solve.hpp"
# Only the public headers: the solvers' kernels, the OpenMP helpers and the CLI stay inside.
for internal in storage_game/stage_kernel.hpp util/parallel.hpp cli/common.hpp results/report_html.hpp; do
  if test -e "$work/moved/include/smg/$internal"; then echo "internal header installed: $internal"; exit 1; fi
done
# The installed headers together compile: the public set is closed under its includes.
(cd "$work/moved/include" && find smg -name '*.hpp' | sort | sed 's/.*/#include "&"/') >"$work/all_headers.cpp"
c++ -std=c++20 -fsyntax-only -fopenmp -I"$work/moved/include" "$work/all_headers.cpp" ||
  { echo "the installed headers include a header that is not installed"; exit 1; }
test -f "$work/moved/share/doc/smg/model.md"
echo "install check passed"
