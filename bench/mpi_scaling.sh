#!/usr/bin/env bash
# Strong scaling of `mpirun -np R smg learn` (docs/parallel.md, bench/README.md "Processes (MPI)"):
# the storage game of storage_1m_users_100_classes.toml with CLASSES classes (default 10,000),
# ITERATIONS FP iterations (default 200), one thread per process, for R = 1 and 2 (or the
# counts given), each run REPEAT times (default 3). Prints per run the wall time, FP's own
# time (smg's note), and per process the time in collectives (MPI_Allreduce, MPI_Allgatherv) and the bytes received
# (SMG_MPI_STATS=1). Usage: bench/mpi_scaling.sh [R...]; build/smg must be built with MPI.
set -euo pipefail
cd "$(dirname "$0")/.."
classes=${CLASSES:-10000}
iterations=${ITERATIONS:-200}
repeat=${REPEAT:-3}
ranks=("$@")
[ ${#ranks[@]} -gt 0 ] || ranks=(1 2)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sed "s/classes = 100\b/classes = $classes/" scenarios/storage_1m_users_100_classes.toml >"$work/scenario.toml"
grep -q "classes = $classes" "$work/scenario.toml"
export OMP_NUM_THREADS=1 SMG_MPI_STATS=1
launcher=(mpirun --bind-to core)
[ "$(id -u)" -ne 0 ] || export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
for r in "${ranks[@]}"; do
  for k in $(seq "$repeat"); do
    start=$(date +%s.%N)
    "${launcher[@]}" -np "$r" build/smg learn "$work/scenario.toml" --iterations "$iterations" --nashconv none \
      --samples 8 --format json --verbose >"$work/out.json" 2>"$work/err.txt"
    end=$(date +%s.%N)
    fp=$(grep -o "FP+MDP: [0-9.]* s" "$work/err.txt" | head -1)
    printf 'R = %d, run %d: %.2f s wall, %s\n' "$r" "$k" "$(echo "$end - $start" | bc)" "$fp"
    grep '^smg: process' "$work/err.txt" | sed 's/^/    /'
  done
done
