#!/usr/bin/env bash
# The leader's exact optimum on G2 (smg price --search exact, docs/model.md 4.7a) against the
# grid and the NLopt refinements, and the per-stage rule's exact optimum on 10^6 users. Prints
# one line per run: value, boxes, wall time (median of RUNS runs, default 3). Usage, from the
# repository root after building smg:
#   bench/exact_pricing.sh [SMG]
set -euo pipefail
smg=${1:-build/smg}
runs=${RUNS:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Runs smg with the arguments RUNS times; prints the median wall seconds, keeps the last JSON.
timed() {
  : >"$work/walls"
  for ((r = 1; r <= runs; r++)); do
    /usr/bin/time -f "%e" -o "$work/time" "$smg" "$@" --format json --quiet >"$work/out.json"
    cat "$work/time" >>"$work/walls"
  done
  sort -g "$work/walls" | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'
}
field() { python3 -c "import json,sys; d=json.load(open('$work/out.json')); print(eval(sys.argv[1]))" "$1"; }

example2=scenarios/example2_50_users.toml
box="--exact-alpha-bounds 15:25 --exact-beta-bounds 15:25"
grid="--alpha 15:25:101 --beta 15:25:101"
echo "== $example2, study rule, alpha, beta in [15, 25]"
w=$(timed price $example2 --search exact $box)
echo "exact:              U = $(field "'%.10f' % d['exact']['leader_payoff']"), sup = $(field "'%.10f' % d['exact']['supremum']"), attained $(field "d['exact']['attained']"), $(field "d['exact']['boxes']") boxes, $w s"
w=$(timed price $example2 $grid)
echo "grid 101 x 101:     U = $(field "'%.10f' % d['best']['leader_payoff']") at ($(field "d['best']['alpha']"), $(field "d['best']['beta']")), $w s"
for method in nelder-mead bobyqa sbplx; do
  w=$(timed price $example2 $grid --refine $method)
  echo "grid + $method: U = $(field "'%.10f' % d['refinement']['best']['leader_payoff']") ($(field "d['refinement']['evaluations']") solves), $w s"
done

# Under constraints (issue 21 §2): the exact search against the best feasible point of the grid.
for limits in "--price-cap 1.1" "--revenue-max 900" "--peak-cap 190"; do
  w=$(timed price $example2 --search exact $box $limits)
  echo "exact $limits: U = $(field "'%.10f' % d['exact']['leader_payoff']"), sup = $(field "'%.10f' % d['exact']['supremum']"), attained $(field "d['exact']['attained']"), binding $(field "d['constraints']['binding']"), $(field "d['exact']['boxes']") boxes, $w s"
  if w=$(timed price $example2 $grid $limits 2>/dev/null); then
    echo "grid 101 x 101 $limits: U = $(field "'%.10f' % d['best']['leader_payoff']") at ($(field "d['best']['alpha']"), $(field "d['best']['beta']")), $w s"
  else
    echo "grid 101 x 101 $limits: no feasible grid point"
  fi
done

# The hourly scenario with the per-stage rule (24 x (alpha_t, beta_t) = 48 parameters): its
# [pricing] made per-stage, [pricing.grid] removed (a per-stage rule has none).
pvdaq=scenarios/pvdaq_hourly_1m_users.toml
python3 - "$pvdaq" "$work/per_stage.toml" <<'PY'
import sys
text = open(sys.argv[1]).read()
old = "alpha = 380000     # 19 x 20,000\nbeta = 400000      # 20 x 20,000\n"
assert old in text
text = text.replace(old, 'rule = "per-stage"\nalpha = [' + ", ".join(["380000"] * 24) + ']\nbeta = [' +
                    ", ".join(["400000"] * 24) + ']\n')
start, end = text.index("[pricing.grid]"), text.index("[leader]")
open(sys.argv[2], "w").write(text[:start] + text[end:])
PY
for pv_box in "360000:400000 380000:420000" "100000:1000000 100000:1000000"; do
  read -r a b <<<"$pv_box"
  echo "== $pvdaq (10^6 users, 24 stages), alpha in [$a], beta in [$b]"
  w=$(timed price $pvdaq --search exact --exact-alpha-bounds $a --exact-beta-bounds $b)
  study=$(field "d['exact']['leader_payoff']")
  echo "study rule, exact:  U = $(field "'%.6f' % d['exact']['leader_payoff']") at ($(field "'%.6g' % d['exact']['best']['alpha']"), $(field "'%.6g' % d['exact']['best']['beta']")), $(field "d['exact']['boxes']") boxes, $w s"
  w=$(timed price "$work/per_stage.toml" --search exact --exact-alpha-bounds $a --exact-beta-bounds $b)
  per_stage=$(field "d['exact']['leader_payoff']")
  echo "per-stage, exact:   U = $(field "'%.6f' % d['exact']['leader_payoff']"), sup = $(field "'%.6f' % d['exact']['supremum']"), converged $(field "d['exact']['converged']"), $(field "d['exact']['boxes']") boxes in 24 problems, $w s"
  echo "per-stage gain over the study rule's exact best: $(python3 -c "print('%.6f' % ($per_stage - $study))")"
done
