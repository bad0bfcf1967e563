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

echo "== procedural houses"
"$BIN/gen_scenes" --config configs/sim/houses.yaml --count 4 --seed 100 --out "$OUT/houses"

echo "== a panorama in the first house's first room"
point=$(python3 -c "import json,sys; p=json.load(open(sys.argv[1]))['rooms'][0]['navigable_point']; print(','.join(map(str,p)))" "$OUT/houses/house_000100.json")
"$BIN/render_pano" --scene "$OUT/houses/house_000100.glb" --position="$point" --heading 0 --out "$OUT/pano"
echo "demo: houses in $OUT/houses (*.glb open in any glTF viewer)"

echo "== a small waypoint dataset (graphs, renders, CWP heatmaps, obstacle maps, occupancy masks)"
"$BIN/build_waypoint_data" --config configs/data/synthetic.yaml \
    --set procedural.train.count=3 --set procedural.val_unseen.count=1 --set graph.max_viewpoints=20 \
    --out "$OUT/waypoints"
cat "$OUT/waypoints/metrics.json"
echo "demo: done. Look at $OUT/pano/strip.png and $OUT/waypoints/vis/*.png"
