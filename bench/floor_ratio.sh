#!/usr/bin/env bash
# CPU time of `smg solve FILE --out DIR` against the floor program (bench/floor_solve.cpp),
# side by side: the two run alternately, `RUNS` times each (default 5), and the medians
# of user + system CPU seconds are compared. Also checks that both wrote the same
# demands.npy. Usage, from the repository root after building smg and smg_floor:
#   bench/floor_ratio.sh [FILE] [BUILD_DIR]
set -euo pipefail
file=${1:-scenarios/synthetic_1m.toml}
build=${2:-build}
runs=${RUNS:-5}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

cpu() {  # prints user + system CPU seconds of the command
  /usr/bin/time -f "%U %S %e %M" -o "$work/time" "$@" >/dev/null
  awk '{printf "%.3f %.3f %d\n", $1 + $2, $3, $4}' "$work/time"
}
median() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }

: >"$work/smg"
: >"$work/floor"
for ((r = 1; r <= runs; r++)); do
  rm -rf "$work/out"
  read -r c w m < <(cpu "$build/smg" solve "$file" --out "$work/out" --quiet)
  echo "$c" >>"$work/smg"
  echo "run $r: smg solve --out   CPU $c s, wall $w s, peak $((m / 1024)) MB" >&2
  read -r c w m < <(cpu "$build/smg_floor" "$file" "$work/floor.npy")
  echo "$c" >>"$work/floor"
  echo "run $r: floor             CPU $c s, wall $w s, peak $((m / 1024)) MB" >&2
done
cmp -s "$work/out/demands.npy" "$work/floor.npy" || echo "warning: demands.npy differs from the floor's" >&2
s=$(median <"$work/smg")
f=$(median <"$work/floor")
awk -v s="$s" -v f="$f" 'BEGIN {printf "median CPU: smg solve --out %.3f s, floor %.3f s, ratio %.2f\n", s, f, s / f}'
