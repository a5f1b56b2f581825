#!/usr/bin/env bash
# The per-stage rule (hourly α_t, β_t: 48 parameters) against the study rule's best on the storage
# game G1 (docs/pricing.md "Hourly prices"), on the value-of-storage scenario (10^5 households in
# 20 classes, 24 stages): the 11 x 11 grid, then a derivative-free refinement warm-started from the
# best grid point's equilibrium, (a) of the study rule's α, β and (b) per stage. Prints U, the
# answer's NashConv (Markov MDP and, where the tree fits, the history tree) and the wall time of
# each whole command. Usage, from the repository root after building smg:
#   bench/per_stage_pricing.sh [SMG]      (EVALS=400 METHOD=sbplx by default; about 15 min each)
# EXTRA adds flags to both runs, e.g. EXTRA="--bill-increase-max 0.05" (the bill constraint).
set -euo pipefail
smg=${1:-build/smg}
evals=${EVALS:-400}
method=${METHOD:-sbplx}
scenario=${SCENARIO:-scenarios/value_of_storage.toml}
bounds="--refine-alpha-bounds 60000:100000 --refine-beta-bounds 100:21000"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

run() {  # name, extra flags: one whole smg price, its wall time and the answer
  local name=$1
  shift
  /usr/bin/time -f "%e" -o "$work/time" "$smg" price "$scenario" --refine "$method" $bounds \
    --refine-max-evaluations "$evals" ${EXTRA:-} "$@" --out "$work/$name" --quiet >/dev/null
  python3 - "$work/$name/price.json" "$name" "$(cat "$work/time")" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
grid, r = d["best"], d["refinement"]
best = r["best"]
tree = best.get("tree_certificate")
print(f"{sys.argv[2]}: grid best U = {grid['leader_payoff']:.1f} at ({grid['alpha']:g}, {grid['beta']:g}); "
      f"refined U = {best['leader_payoff']:.1f} ({r['evaluations']} solves, {r['stop_reason']}), "
      f"NashConv {best['nashconv_mean']:.3g} per user ({best['nashconv_method']})"
      + (f", tree {tree['nashconv_mean']:.3g}" if tree else "") + f"; {float(sys.argv[3]):.0f} s")
PY
}

echo "== $scenario, $method, at most $evals solves per refinement"
run study
run per_stage --refine-per-stage true
