#!/usr/bin/env bash
# Installs what smg needs on Debian 12 (as root, or with sudo) and builds it in ./build.
# --test: also what the test and CI path needs beyond the tool (scripts/test.sh passes it):
# clang 14 with the sanitizer runtimes and libFuzzer (libclang-rt-14-dev), its OpenMP runtime and
# llvm-symbolizer (llvm-14), for the sanitizer build and the fuzz targets (scripts/fuzz.sh).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(g++ cmake make pkg-config libtomlplusplus-dev nlohmann-json3-dev libcli11-dev libfmt-dev
          libgtest-dev libgmock-dev libbenchmark-dev libcsv-dev libhowardhinnant-date-dev
          libnlopt-cxx-dev              # derivative-free refinement of the best price
          libssl-dev                    # SHA-256 of the inputs in results' metadata
          libopenmpi-dev openmpi-bin    # mpirun -np R smg ... (docs/parallel.md)
          coinor-libclp-dev             # the LP of the CCE band (leader/cce_band.hpp)
          python3-matplotlib chromium   # smg report: figures (run by /usr/bin/python3), page screenshot test
          pybind11-dev python3-dev python3-numpy python3-pandas python3-pytest  # import smg, its tests
          python3-hypothesis            # property tests (python/tests/test_properties.py)
          python3-pytest-xdist          # pytest -n: the Python tests on every core (scripts/test.sh)
          python3-setuptools python3-wheel python3-pybind11 python3-build python3-venv  # pip install . (pyproject.toml)
          python3-xarray mypy python3-nbclient python3-nbformat python3-ipykernel  # labelled results, stubs, notebook
          help2man)                     # the manual page smg.1 from the program's help
if [ "${1:-}" = "--test" ]; then
  packages+=(clang-14 libclang-rt-14-dev libomp-14-dev llvm-14)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q "${missing[@]}"
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DSMG_BUILD_TESTS=ON -DSMG_BUILD_BENCH=ON -DSMG_BUILD_PYTHON=ON >/dev/null
cmake --build build -j "$(nproc)"
