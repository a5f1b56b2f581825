#!/usr/bin/env bash
# Sets up, builds and runs the tests, in steps (all four by default, as CI runs them through
# .ci/run, or the ones named):
#   release   the GoogleTest suite of the Release build in build/ (ctest)
#   python    the Python package's tests (pytest, python/tests/) against build/python and build/smg,
#             one worker per core (pytest-xdist: each test runs alone in one worker, as before)
#   sanitize  the same suite built by clang-14 with AddressSanitizer + UndefinedBehaviorSanitizer
#             and libstdc++ assertions in build-asan/ (every test but those a sanitizer cannot
#             run), where the fuzz targets are built too
#   fuzz      each libFuzzer target of fuzz/ for FUZZ_SECONDS (default 20) on its corpus
#             (scripts/fuzz.sh, in build-asan/)
# The whole run must stay under 30 minutes on 2 cores (bench/README.md, "CI run time").
# Usage: scripts/test.sh [STEP...]. A new step is one more case below.
set -euo pipefail
cd "$(dirname "$0")/.."
steps=("$@")
[ ${#steps[@]} -gt 0 ] || steps=(release python sanitize fuzz)
jobs=$(nproc)

# Tests the sanitizer build cannot run, and why (the release step runs them):
#   MemoryLimitCli.*  run smg under `ulimit -v`; AddressSanitizer reserves terabytes of
#                     address space for its shadow memory and cannot start under that limit.
#   Install.*         builds a consumer project with the default compiler and flags against the
#                     installed library, which here is instrumented (ASan, UBSan, libFuzzer
#                     coverage) and cannot link without the sanitizer runtimes.
#   WaitPolicy.*      check libgomp's OMP_DISPLAY_ENV report of the wait policy smg chooses; the
#                     instrumented build is clang's and links LLVM's libomp, which reports otherwise.
#   StorageDocuments.ThePolicyIsStreamedWithoutBuildingItInMemory
#   PolicyReader.ALargePolicyIsReadWithoutItsTextInMemory
#   SolutionDocument.ManyStagesAreStreamedWithoutBuildingThemInMemory
#   PriceDocument.ALargeGridIsStreamedWithoutBuildingItInMemory
#   PricingDocument.EachGridPointTakesNoMoreThanTheSearchEstimates
#   PriceTable.ALargeGridIsWrittenRowByRow, SolutionTable.ManyStagesAreWrittenRowByRow
#   ChainDocument.ManyStagesAndLevelsAreStreamedWithoutBuildingThemInMemory
#   ChainTable.ManyStagesAndLevelsAreWrittenRowByRow
#   IndicatorsDocument.ManyBillsAreStreamedWithoutBuildingThemInMemory
#                     measure the heap's growth with glibc's mallinfo2; AddressSanitizer replaces
#                     malloc, and mallinfo2 sees none of it.
#   ReportFilesLarge.*
#                     the checks of ReportFiles.* (which the sanitizer step runs, on the bundled small
#                     scenarios) on two 10^6-user scenarios: 80 s of CPU under the sanitizers, too much
#                     of the 30-minute budget; the release step runs them.
sanitizer_excluded='^(MemoryLimitCli\.|Install\.|WaitPolicy\.|ReportFilesLarge\.|StorageDocuments\.ThePolicyIsStreamedWithoutBuildingItInMemory$|PolicyReader\.ALargePolicyIsReadWithoutItsTextInMemory$|SolutionDocument\.ManyStagesAreStreamedWithoutBuildingThemInMemory$|PriceDocument\.ALargeGridIsStreamedWithoutBuildingItInMemory$|PricingDocument\.EachGridPointTakesNoMoreThanTheSearchEstimates$|PriceTable\.ALargeGridIsWrittenRowByRow$|SolutionTable\.ManyStagesAreWrittenRowByRow$|ChainDocument\.ManyStagesAndLevelsAreStreamedWithoutBuildingThemInMemory$|ChainTable\.ManyStagesAndLevelsAreWrittenRowByRow$|IndicatorsDocument\.ManyBillsAreStreamedWithoutBuildingThemInMemory$)'

started=$SECONDS
scripts/setup.sh --test
echo "test.sh: setup and release build: $((SECONDS - started)) s"
for step in "${steps[@]}"; do
  step_start=$SECONDS
  case "$step" in
    release)
      ctest --test-dir build --output-on-failure -j "$jobs"
      ;;
    python)
      /usr/bin/python3 -m pytest -q -n "$jobs" python/tests
      ;;
    sanitize)
      scripts/fuzz.sh build
      cmake --build build-asan -j "$jobs"
      symbolizer=external_symbolizer_path=/usr/lib/llvm-14/bin/llvm-symbolizer  # reports with file:line
      # LeakSanitizer ignores only what LLVM's OpenMP runtime keeps until exit (tests/sanitizer/lsan.supp).
      LSAN_OPTIONS=suppressions=$PWD/tests/sanitizer/lsan.supp \
        ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:$symbolizer \
        UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:$symbolizer \
        ctest --test-dir build-asan --output-on-failure -j "$jobs" -E "$sanitizer_excluded"
      ;;
    fuzz)
      scripts/fuzz.sh "${FUZZ_SECONDS:-20}"
      ;;
    *)
      echo "test.sh: unknown step '$step' (release, python, sanitize, fuzz)" >&2
      exit 2
      ;;
  esac
  echo "test.sh: $step: $((SECONDS - step_start)) s"
done
echo "test.sh: all steps: $((SECONDS - started)) s"
