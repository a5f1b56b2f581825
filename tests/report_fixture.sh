#!/bin/sh
# One `smg report` shared by the tests of a report suite (a ctest fixture, CMakeLists.txt):
#   report_fixture.sh DIR SMG ARGS...   runs SMG ARGS... --out DIR/report
# and writes beside it stdout, stderr, exit_code and args (ARGS, one a line), which the suite
# reads (tests/report_checks.hpp, shared_report) instead of running the report in every test's
# process. Its own exit status is 0 unless DIR cannot be written: the tests judge the run.
set -u
dir=$1 smg=$2
shift 2
rm -rf "$dir" && mkdir -p "$dir" || exit 1
printf '%s\n' "$@" > "$dir/args"
"$smg" "$@" --out "$dir/report" > "$dir/stdout" 2> "$dir/stderr"
echo $? > "$dir/exit_code"
