#!/usr/bin/env bash
# Formats breaksim's C++ sources (src, tests, bench, tools) with clang-format 14 and the
# checked-in .clang-format. Usage: scripts/format.sh [--check]
#   (no option)  rewrites the files in place
#   --check      changes nothing; lists the files that are not formatted and exits 1 if any
set -euo pipefail
cd "$(dirname "$0")/.."
cf=""
for c in clang-format-14 clang-format; do
  if command -v "$c" >/dev/null; then cf="$c"; break; fi
done
if [ -z "$cf" ]; then
  echo "format: clang-format is not installed (apt-get install clang-format)" >&2
  exit 2
fi
if ! "$cf" --version | grep -q "version 14\."; then
  echo "format: warning: $("$cf" --version) is not clang-format 14; its output may differ from CI's" >&2
fi
mapfile -t files < <(git ls-files -- 'src/*.cpp' 'src/*.hpp' 'tests/*.cpp' 'tests/*.hpp' 'bench/*.cpp' 'tools/*.cpp')
if [ "${1:-}" = "--check" ]; then
  bad=()
  for f in "${files[@]}"; do
    if ! "$cf" --style=file "$f" | cmp -s - "$f"; then bad+=("$f"); fi
  done
  if ((${#bad[@]})); then
    printf 'format: not formatted (run scripts/format.sh): %s\n' "${bad[@]}" >&2
    exit 1
  fi
  echo "format: ${#files[@]} files formatted" >&2
else
  "$cf" --style=file -i "${files[@]}"
fi
