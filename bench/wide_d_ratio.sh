#!/usr/bin/env bash
# Issue 13's wide-D figure: CPU time (user + system, median of `RUNS` runs, default 3) of
# `smg solve FILE --quiet` and `smg price FILE --quiet` on a scenario with D = {0..4} and on
# the same scenario with D = {0..1000}, run alternately. Usage, from the repository root
# after building smg:
#   bench/wide_d_ratio.sh [NARROW_FILE] [WIDE_FILE] [SMG]
set -euo pipefail
narrow=${1:-bench/g2_10k_users_d4.toml}
wide=${2:-bench/g2_10k_users_d1000.toml}
smg=${3:-build/smg}
runs=${RUNS:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

cpu() {  # prints user + system CPU seconds, wall seconds and peak KB of the command
  /usr/bin/time -f "%U %S %e %M" -o "$work/time" "$@" >/dev/null
  awk '{printf "%.2f %.2f %d\n", $1 + $2, $3, $4}' "$work/time"
}
median() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }

for command in solve price; do
  : >"$work/narrow"
  : >"$work/wide"
  for ((r = 1; r <= runs; r++)); do
    for kind in narrow wide; do
      file=$narrow
      [[ $kind == wide ]] && file=$wide
      read -r c w m < <(cpu "$smg" "$command" "$file" --quiet)
      echo "$c" >>"$work/$kind"
      echo "run $r: smg $command $file: CPU $c s, wall $w s, peak $((m / 1024)) MB" >&2
    done
  done
  awk -v c="$command" -v n="$(median <"$work/narrow")" -v w="$(median <"$work/wide")" \
    'BEGIN {printf "median CPU of smg %s: D = {0..4} %.2f s, D = {0..1000} %.2f s, ratio %.1f\n", c, n, w, w / n}'
done
