#!/usr/bin/env bash
# Sets up (installs missing packages, configures, builds) and runs the test suite with CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
ctest --test-dir build --output-on-failure -j"$(nproc 2>/dev/null || echo 2)" "$@"
# The input readers' fuzzer, for a bounded time (FUZZ_SECONDS per target; 0 skips it).
if [ "${FUZZ_SECONDS:-60}" != 0 ]; then bash scripts/fuzz.sh "${FUZZ_SECONDS:-60}"; fi
