#!/usr/bin/env bash
# The manual page smg.1, made from the program's own help (help2man, Debian `help2man`): the
# overview from `smg --help`, then one section per command with its `smg COMMAND --help`, so
# the page lists every flag as the program knows it. Usage: scripts/man_page.sh SMG OUT.
# Built by CMake (target `man`, when help2man is installed) and installed to share/man/man1.
set -euo pipefail
smg=$1 out=$2
version=$("$smg" --version | cut -d' ' -f1)
include=$(mktemp)
trap 'rm -f "$include"' EXIT
{
  echo "[COMMANDS]"
  for command in $("$smg" --help | sed -n '/^Subcommands:/,$p' | awk 'NR > 1 && NF { print $1 }'); do
    echo ".SS \"smg $command\""
    echo ".nf"
    # roff: a leading dot or quote would be read as a request; backslashes are escaped.
    "$smg" "$command" --help | sed -e "s|^Usage: [^ ]*smg |Usage: smg |" -e 's/\\/\\e/g' -e "s/^\([.']\)/\\\\\&\1/"
    echo ".fi"
  done
  echo "[SEE ALSO]"
  echo "The model, the options and the file formats: docs/ in the source, installed in share/doc/smg"
  echo "(model.md, options.md, output-format.md, parallel.md)."
} >"$include"
help2man --no-info --section=1 --version-string="smg $version" \
  --name="Stackelberg Markov games for real-time electricity pricing" --include="$include" "$smg" -o "$out.tmp"
mv "$out.tmp" "$out"
