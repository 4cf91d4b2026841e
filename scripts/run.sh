#!/usr/bin/env bash
# Sets up (installs missing packages, configures, builds) and runs the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
for material in copper_ore limestone; do
  echo "# ${material}, 5.47 mm: breakage probability 0.1 % .. 99.99 %"
  ./build/breaksim model --material "$material" --size 5.47mm \
    --probabilities 0.001,0.01,0.05,0.1,0.25,0.5,0.75,0.9,0.95,0.99,0.9999
done
