#!/usr/bin/env bash
# `mpirun -np R smg price` on the storage game (docs/parallel.md, bench/README.md "Processes
# (MPI)"): value_of_storage.toml on a grid of ALPHAS α rows (default 4) × BETAS β columns
# (default 6), ITERATIONS FP iterations per point (default 200), one thread per process, for
# R = 1, 2 (or the counts given), each run REPEAT times (default 2). The rows after column 0
# are dealt to the processes; column 0 is shared by classes. GAME=g2: the demand game G2 of
# pvdaq_hourly_1m_users.toml (10^6 users, 24 stages) on ALPHAS × BETAS points (default 4 × 6),
# dealt round by round. Prints the wall time per run and checks that every run wrote the bytes
# of the first. Usage: [GAME=g2] bench/mpi_pricing.sh [R...]; build/smg must be built with MPI.
set -euo pipefail
cd "$(dirname "$0")/.."
alphas=${ALPHAS:-4} betas=${BETAS:-6} iterations=${ITERATIONS:-200} repeat=${REPEAT:-2}
ranks=("$@")
[ ${#ranks[@]} -gt 0 ] || ranks=(1 2)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1
launcher=(mpirun --bind-to core)
[ "$(id -u)" -ne 0 ] || export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
if [ "${GAME:-g1}" = g2 ]; then
  args=(price scenarios/pvdaq_hourly_1m_users.toml --alpha "340000:440000:$alphas" --beta "360000:460000:$betas" --quiet)
else
  args=(price scenarios/value_of_storage.toml --alpha "60000:100000:$alphas" --beta "1000:21000:$betas"
        --iterations "$iterations" --quiet)
fi
for r in "${ranks[@]}"; do
  for k in $(seq "$repeat"); do
    start=$(date +%s.%N)
    "${launcher[@]}" -np "$r" build/smg "${args[@]}" --out "$work/r$r-$k" >"$work/r$r-$k.txt"
    end=$(date +%s.%N)
    printf 'R = %d, run %d: %.2f s wall\n' "$r" "$k" "$(echo "$end - $start" | bc)"
    first=$(ls -d "$work"/r*-1 | head -1)
    diff -r "$first" "$work/r$r-$k" >/dev/null || { echo "R = $r wrote other bytes than $first"; exit 1; }
  done
done
