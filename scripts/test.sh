#!/usr/bin/env bash
# Sets up (installs missing packages, configures, builds) and runs the test suite with CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
ctest --test-dir build --output-on-failure -j"$(nproc 2>/dev/null || echo 2)" "$@"
# The input readers' fuzzer on a fresh corpus for a fixed number of inputs per target, so that CI
# runs the same inputs on every machine (FUZZ_SECONDS=N explores for N s per target instead,
# keeping the corpus; FUZZ_SECONDS=0 skips it).
if [ "${FUZZ_SECONDS:-}" = 0 ]; then
  :
elif [ -n "${FUZZ_SECONDS:-}" ]; then
  bash scripts/fuzz.sh "$FUZZ_SECONDS"
else
  rm -rf build-fuzz/corpus-toml build-fuzz/corpus-mesh
  FUZZ_RUNS_TOML=4000 FUZZ_RUNS_MESH=300 bash scripts/fuzz.sh
fi
