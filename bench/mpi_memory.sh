#!/usr/bin/env bash
# Memory per process of `mpirun -np R smg learn` (docs/parallel.md "What each process holds",
# bench/README.md "Memory per process"): the storage game of storage_1m_users_100_classes.toml
# with CLASSES classes (default 10,000), ITERATIONS FP iterations (default 50), NashConv NASHCONV
# (default none; or markov), one thread per process, oversubscribed, for R = 1, 2, 4, 8 (or the
# counts given). Each process runs under /usr/bin/time -v; prints per R its maximum resident set
# size per rank (MB) and the wall time. SMG (default build/smg) is the program measured. With
# WRITE=1 the run also writes --out (policy.json, policy.csv, ... into the temporary folder, whose
# size is printed and which is removed after each run): rank 0's peak while it writes the whole
# policy received block by block. At 10^4 classes the folder is about 9 GB: check `df` first.
# With BOUND=S the run also bounds NashConv by information relaxation on S renewable paths
# (`--bound information-relaxation --bound-samples S`, the Markov penalty).
# Usage: bench/mpi_memory.sh [R...]. One run at a time: check `free -g` before a large CLASSES.
set -euo pipefail
cd "$(dirname "$0")/.."
classes=${CLASSES:-10000}
iterations=${ITERATIONS:-50}
nashconv=${NASHCONV:-none}
write=${WRITE:-0}
bound=${BOUND:-0}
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
  out=()
  [ "$write" = 0 ] || out=(--out "$work/out")
  [ "$bound" = 0 ] || out+=(--bound information-relaxation --bound-samples "$bound")
  start=$(date +%s.%N)
  mpirun --oversubscribe --bind-to none -x OMP_NUM_THREADS -x RSS_DIR -np "$r" "$work/wrap.sh" "$smg" learn \
    "$work/scenario.toml" --iterations "$iterations" --nashconv "$nashconv" "${out[@]}" --quiet >/dev/null
  end=$(date +%s.%N)
  written=""
  if [ "$write" != 0 ]; then
    written=", wrote $(du -sh "$work/out" | cut -f1)"
    rm -rf "$work/out"
  fi
  rss=$(for k in $(seq 0 $((r - 1))); do
    awk '/Maximum resident/ {printf "%d ", $6 / 1024}' "$work/rss.$k"
  done)
  cpu=$(for k in $(seq 0 $((r - 1))); do
    awk '/User time|System time/ {s += $NF} END {printf "%.0f ", s}' "$work/rss.$k"
  done)
  printf 'classes %d, nashconv %s, bound paths %s, R = %d: %.1f s wall%s; MB per rank 0..%d: %s; CPU s per rank: %s\n' \
    "$classes" "$nashconv" "$bound" "$r" "$(echo "$end - $start" | bc)" "$written" $((r - 1)) "$rss" "$cpu"
done
