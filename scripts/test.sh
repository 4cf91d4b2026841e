#!/usr/bin/env bash
# The test command of the README and of CI (.ci/run): setup (installs missing packages,
# configures, builds build/ in Release), the format check, the Release suite with CTest, the sanitizer
# suite (a Debug build with AddressSanitizer and UndefinedBehaviorSanitizer in build-asan), and a
# bounded libFuzzer run. Extra arguments go to both ctest runs (e.g. -R Tavares).
#   SANITIZE=0  skips the sanitizer suite (said on stderr; CI never sets it)
#   FUZZ_SECONDS=N  fuzzes N s per target instead of the fixed input counts; 0 skips the fuzzer
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc 2>/dev/null || echo 2)
bash scripts/setup.sh
bash scripts/format.sh --check  # after setup, which installs clang-format-14
ctest --test-dir build --output-on-failure -j"$jobs" "$@"

# The sanitizer suite: the same tests on a Debug build (-O1, BREAKSIM_ASSERT on) with ASan and
# UBSan; any finding fails its test. Test timeouts are scaled by BREAKSIM_TIMEOUT_SCALE (the
# sanitizers slow the code down). Every test runs, none is reduced.
if [ "${SANITIZE:-1}" = 0 ]; then
  echo "test: SANITIZE=0: the sanitizer suite was not run" >&2
else
  if [ ! -f build-asan/CMakeCache.txt ]; then
    # Without the Python module and MPI: an ASan-built extension cannot be loaded by a Python
    # built without ASan, and Open MPI's runtime is not built for it; both layers are tested by
    # the Release suite above (their own code is thin bindings and message passing).
    cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DBREAKSIM_SANITIZE=ON -DBREAKSIM_BENCH=OFF \
      -DBREAKSIM_PYTHON=OFF -DBREAKSIM_MPI=OFF -DBREAKSIM_TIMEOUT_SCALE=6 >&2
  fi
  cmake --build build-asan -j"$jobs" >&2
  # Leak detection is off, as in scripts/fuzz.sh: assimp 5.2 leaks on malformed PLY bodies (not
  # ours). Not yet checked whether the rest of the suite is leak-free (OSMesa, PLplot); ASan still
  # reports every invalid access and UBSan every undefined operation.
  ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j"$jobs" "$@"
fi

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
