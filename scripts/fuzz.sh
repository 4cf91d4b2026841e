#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang (ASan + UBSan) and runs each for a
# bounded time on the checked-in seed corpus. Usage: scripts/fuzz.sh [seconds per target, 60]
# Prints libFuzzer's final statistics (executions, coverage); exits non-zero on a finding,
# whose input libFuzzer writes to build-fuzz/TARGET-crash-* (or -timeout-*): turn it into a
# corpus case. Leak detection is off: assimp 5.2 leaks 1.4 kB on some malformed PLY bodies
# (tests/fuzz/corpus/mesh/ply_body_leak), harmless in a one-shot process and not ours to fix.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
if ! command -v clang++ >/dev/null; then
  echo "fuzz: clang++ is not installed (apt-get install clang); skipped" >&2
  exit 0
fi
mkdir -p build-fuzz
srcs=(tests/fuzz/fuzz_inputs.cpp src/scene/toml_reader.cpp src/scene/materials.cpp src/scene/mesh.cpp
      src/scene/drop_scene.cpp src/core/units.cpp src/core/text.cpp src/core/geometry.cpp src/core/output_dir.cpp
      src/core/size_distribution.cpp src/model/material.cpp src/model/tavares.cpp src/sim/convex_hull.cpp
      src/sim/settings.cpp src/fragmenter/settings.cpp src/scene/fragmenter_settings.cpp)
bin=build-fuzz/fuzz_inputs
if [ ! -x "$bin" ] || [ -n "$(find src tests/fuzz \( -name '*.cpp' -o -name '*.hpp' \) -newer "$bin" 2>/dev/null | head -1)" ]; then
  echo "fuzz: building $bin" >&2
  clang++ -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
    -Isrc -I/usr/include/eigen3 $(pkg-config --cflags bullet-float64) -DTOML_HEADER_ONLY=0 -DTOML_SHARED_LIB=1 \
    -DBREAKSIM_ASSETS_DIR="\"$PWD/assets\"" "${srcs[@]}" -o "$bin" \
    -ltomlplusplus -lassimp $(pkg-config --libs bullet-float64)
fi
status=0
for t in toml mesh; do
  # A fixed number of inputs per target (FUZZ_RUNS_TOML, FUZZ_RUNS_MESH) makes the run the same
  # on every machine (libFuzzer with -seed=1 on a fresh corpus); otherwise `seconds` bounds it.
  runs_var="FUZZ_RUNS_$(echo "$t" | tr a-z A-Z)"
  if [ -n "${!runs_var:-}" ]; then bound="-runs=${!runs_var}"; else bound="-max_total_time=$seconds"; fi
  mkdir -p "build-fuzz/corpus-$t"
  echo "fuzz: $t ($bound)" >&2
  # Seeds from the checked-in corpus; new inputs go to build-fuzz/corpus-$t (not checked in).
  if ! ASAN_OPTIONS=detect_leaks=0 FUZZ_TARGET=$t BREAKSIM_ASSETS="$PWD/assets" "$bin" -seed=1 -detect_leaks=0 "$bound" -max_len=65536 -rss_limit_mb=2048 \
      -timeout=20 -print_final_stats=1 -artifact_prefix="build-fuzz/$t-" "build-fuzz/corpus-$t" "tests/fuzz/corpus/$t" \
      2> "build-fuzz/$t.log"; then
    status=1
    echo "fuzz: $t found a problem; see build-fuzz/$t.log and build-fuzz/$t-*" >&2
  fi
  grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb|stat::new_units_added)|^#[0-9]+.*DONE|cov:" "build-fuzz/$t.log" | tail -4 >&2
done
exit $status
