#!/usr/bin/env bash
# The demo: installs what is missing, builds, then runs the main job on the embedded default
# data (procedural houses). Writes everything under runs/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
OUT=${OUT:-runs/demo}
mkdir -p "$OUT"
BIN=build/bin

echo "== toolkit"
"$BIN/smartway_info" --config configs/smoke/smartway_info.yaml --out "$OUT/info"
