#!/usr/bin/env bash
# Regenerates the sample frames in renders/ from the default drop scene (copper ore, 48 drops
# at P0 = 50 %): before impact, at breakage, fragments flying. Needs a built tree (scripts/setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
./build/breaksim drop --count 8 --after 0.6ms --frames "$tmp/frames" --frame-interval 0.02ms \
  --frame-width 800 --frame-height 450 --out "$tmp/run" --quiet
mkdir -p renders
cp "$tmp/frames/frame_000001.png" renders/drop_before_impact.png
cp "$tmp/frames/frame_000003.png" renders/drop_at_breakage.png
cp "$tmp/frames/frame_000020.png" renders/drop_fragments_flying.png
echo "renders: wrote renders/drop_before_impact.png, drop_at_breakage.png, drop_fragments_flying.png"
