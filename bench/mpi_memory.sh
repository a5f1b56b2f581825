#!/usr/bin/env bash
# Memory per process of `mpirun -np R smg learn` (docs/parallel.md "What each process holds",
# bench/README.md "Memory per process"): the storage game of storage_1m_users_100_classes.toml
# with CLASSES classes (default 10,000), ITERATIONS FP iterations (default 50), NashConv NASHCONV
# (default none; or markov), one thread per process, oversubscribed, for R = 1, 2, 4, 8 (or the
# counts given). Each process runs under /usr/bin/time -v; prints per R its maximum resident set
# size per rank (MB) and the wall time. SMG (default build/smg) is the program measured.
# Usage: bench/mpi_memory.sh [R...]. One run at a time: check `free -g` before a large CLASSES.
set -euo pipefail
cd "$(dirname "$0")/.."
classes=${CLASSES:-10000}
iterations=${ITERATIONS:-50}
nashconv=${NASHCONV:-none}
smg=$(realpath "${SMG:-build/smg}")
ranks=("$@")
[ ${#ranks[@]} -gt 0 ] || ranks=(1 2 4 8)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sed "s/classes = 100\b/classes = $classes/" scenarios/storage_1m_users_100_classes.toml >"$work/scenario.toml"
grep -q "classes = $classes" "$work/scenario.toml"
cat >"$work/wrap.sh" <<'WRAP'
#!/bin/sh
exec /usr/bin/time -v -o "$RSS_DIR/rss.${OMPI_COMM_WORLD_RANK}" "$@"
WRAP
chmod +x "$work/wrap.sh"
export OMP_NUM_THREADS=1 RSS_DIR="$work"
[ "$(id -u)" -ne 0 ] || export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
for r in "${ranks[@]}"; do
  rm -f "$work"/rss.*
  start=$(date +%s.%N)
  mpirun --oversubscribe --bind-to none -x OMP_NUM_THREADS -x RSS_DIR -np "$r" "$work/wrap.sh" "$smg" learn \
    "$work/scenario.toml" --iterations "$iterations" --nashconv "$nashconv" --quiet >/dev/null
  end=$(date +%s.%N)
  rss=$(for k in $(seq 0 $((r - 1))); do
    awk '/Maximum resident/ {printf "%d ", $6 / 1024}' "$work/rss.$k"
  done)
  printf 'classes %d, nashconv %s, R = %d: %.1f s wall; MB per rank 0..%d: %s\n' "$classes" "$nashconv" "$r" \
    "$(echo "$end - $start" | bc)" $((r - 1)) "$rss"
done
