#!/usr/bin/env bash
# The manual page (scripts/man_page.sh) against the program: every command has its section and
# every flag of every command's --help is on the page, as man renders it.
# Usage: check_man_page.sh SMG MANPAGE
set -euo pipefail
smg=$1 page=$2
text=$(MANWIDTH=200 man -l "$page" 2>/dev/null | col -b)
fail() { echo "check_man_page: FAIL: $*"; exit 1; }
grep -q '^NAME' <<<"$text" || fail "no NAME section"
grep -q "smg - Stackelberg Markov games" <<<"$text" || fail "NAME does not say what smg is"
commands=$("$smg" --help | sed -n '/^Subcommands:/,$p' | awk 'NR > 1 && NF { print $1 }')
[ -n "$commands" ] || fail "smg --help lists no commands"
count=0
for command in $commands; do
  grep -q "^ *smg $command\$" <<<"$text" || fail "no section for smg $command"
  for flag in $("$smg" "$command" --help | grep -o -- '--[a-z][a-z0-9-]*' | sort -u); do
    grep -q -- "$flag" <<<"$text" || fail "smg $command's $flag is not on the page"
    count=$((count + 1))
  done
done
echo "check_man_page: $(wc -w <<<"$commands") commands, $count flags, all on the page"
