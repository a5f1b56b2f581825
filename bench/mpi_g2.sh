#!/usr/bin/env bash
# `mpirun -np R smg solve` on G2 with the users shared out (docs/parallel.md, bench/README.md
# "Processes (MPI)"): scenarios/synthetic_1m.toml (T = 24, L = 5: 120 stage games) scaled to
# USERS users of distinct θ (default 10^7; renewables and prices scaled with them), solved
# with --out (demands.npy, values.npy, theta.npy written), one thread per process. Prints for
# `smg solve` alone and for each R the wall time and every process's peak RSS (/usr/bin/time -v
# per rank), and checks that each folder has the bytes of the run alone.
# Usage: bench/mpi_g2.sh [R...] (default 1 2 3); build/smg must be built with MPI.
set -euo pipefail
cd "$(dirname "$0")/.."
users=${USERS:-10000000}
ranks=("$@")
[ ${#ranks[@]} -gt 0 ] || ranks=(1 2 3)
work=$(mktemp -d -p "${WORK_DIR:-/tmp}")
trap 'rm -rf "$work"' EXIT
scale=$(echo "$users / 1000000" | bc -l)
python3 - "$users" "$scale" >"$work/scenario.toml" <<'PY'
import re, sys
users, scale = int(sys.argv[1]), float(sys.argv[2])
text = open("scenarios/synthetic_1m.toml").read()
body = text.split("[renewables]", 1)[1]
def scaled(m):
    return str(round(float(m.group(0).replace("_", "")) * scale))
head, rest = body.split("transition", 1)
head = re.sub(r"-?[0-9][0-9_]*", scaled, head)
rest = re.sub(r"(alpha|beta) = ([0-9_]+)\n", lambda m: f"{m.group(1)} = {scaled(re.match('[0-9_]+', m.group(2)))}\n", rest)
rest = rest.replace("count = 1_000_000", f"count = {users}")
print(f'name = "synthetic, {users} users"\n[renewables]' + head + "transition" + rest)
PY
export OMP_NUM_THREADS=1
[ "$(id -u)" -ne 0 ] || export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
peak() { grep -h "Maximum resident" "$@" | awk '{printf "%s%.0f MB", sep, $6 / 1024; sep=", "}'; }
start=$(date +%s.%N)
/usr/bin/time -v -o "$work/time-alone" build/smg solve "$work/scenario.toml" --out "$work/alone" --quiet >"$work/alone.txt"
end=$(date +%s.%N)
printf 'smg alone: %.2f s wall, peak RSS %s\n' "$(echo "$end - $start" | bc)" "$(peak "$work/time-alone")"
for r in "${ranks[@]}"; do
  rm -f "$work"/time-rank-*
  start=$(date +%s.%N)
  mpirun --bind-to none --oversubscribe -np "$r" sh -c "exec /usr/bin/time -v -o $work/time-rank-\$OMPI_COMM_WORLD_RANK build/smg solve $work/scenario.toml --out $work/np$r --quiet" >"$work/np$r.txt"
  end=$(date +%s.%N)
  same=same; cmp -s "$work/alone.txt" "$work/np$r.txt" || same=DIFFERENT
  for f in "$work/alone"/*; do cmp -s "$f" "$work/np$r/$(basename "$f")" || same=DIFFERENT; done
  printf 'mpirun -np %d: %.2f s wall, peak RSS per process %s; stdout and files %s\n' "$r" \
    "$(echo "$end - $start" | bc)" "$(peak $(ls "$work"/time-rank-* | sort -V))" "$same"
  rm -rf "$work/np$r"
done
