#!/usr/bin/env bash
# Sets up (installs missing packages, configures, builds) and runs the main job: the reference
# paper's drop test on the built-in defaults (breaksim validate), results in results/validate/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
./build/breaksim validate --out results/validate "$@"
echo "main job: plots in results/validate/*.png, table in results/validate/summary.json"
