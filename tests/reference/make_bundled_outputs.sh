#!/usr/bin/env bash
# Writes bundled_outputs.sha256: the SHA-256 of the stdout and of every --out file of each
# command in bundled_outputs.txt, run by BINARY from the repository root. The committed
# manifest was made once by the smg of main at 34d5fdb, before the demand-game solver was
# rewritten for speed (issue 13); bundled_outputs_test.cpp checks that today's smg writes
# the same bytes. Entries were regenerated for two intended changes since: NashConv in G1 as
# both the sum over users and the mean per user (issue 8; example3_3_users-*), the
# scenarios' names in the study's numbering (issue 9; example2_50_users-*, example3_3_users-*),
# and results that describe themselves (issue 11; every entry): a `metadata` block in every
# JSON (version without the git revision, scenario file and SHA-256, units, options), `level`
# beside `omega` in stages (JSON, stages.csv, the table), `on_grid_edge` in price's best point,
# demands.csv in long format with users.csv, theta.npy and values.npy beside it; checked first
# by diffing the old outputs against the new ones with exactly these changes undone; and CSV files
# that pandas reads without surprises (issue 24): real numbers of stages.csv and demands.csv's omega
# with a decimal point ("20.0"), fip_trace.csv's updated_user 0 (not empty) on the converged
# iteration (stages.csv, demands.csv, fip_trace.csv of every entry that has them), checked by
# reading old and new cell by cell: the same numbers, only these spellings changed; and every grid
# point's NE gap on G2 (issue 24): grid.csv's ne_gap on every row and in price.json's grid (the
# *-price entries' grid.csv, price.json and stdout), checked by emptying that cell (dropping the
# key) on every point but the best: each then hashes to its earlier entry. (The .smg-output
# manifests this script now also lists are not pinned: bundled_outputs_test.cpp skips them.)
# Regenerate only for an intended change of the outputs, from a build of
# main from before that change:
#   tests/reference/make_bundled_outputs.sh path/to/old/smg > tests/reference/bundled_outputs.sha256
set -euo pipefail
binary=$(realpath "$1")
here=$(dirname "$(realpath "$0")")
cd "$here/../.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
while read -r id args; do
  [[ -z "$id" || "$id" == \#* ]] && continue
  mkdir -p "$work/$id"
  # shellcheck disable=SC2086  # the arguments are words
  "$binary" ${args//\{dir\}/$work/$id/out} >"$work/$id/stdout"
done <"$here/bundled_outputs.txt"
(cd "$work" && find . -type f | sed 's|^\./||' | LC_ALL=C sort | xargs sha256sum)
