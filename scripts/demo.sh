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

echo "== the waypoint dataset: 16 train + 4 unseen houses (graphs, renders, heatmaps, obstacle maps, occupancy)"
"$BIN/build_waypoint_data" --config configs/data/synthetic.yaml \
    --set procedural.train.count=16 --set procedural.val_unseen.count=4 --set graph.max_viewpoints=30 \
    --out "$OUT/waypoints"

echo "== train the waypoint predictor (configs/waypoint/demo.yaml)"
"$BIN/train_waypoint" --config configs/waypoint/demo.yaml \
    --set train.train_data="$OUT/waypoints/train.h5" --set train.val_data="$OUT/waypoints/val_seen.h5" \
    --out "$OUT/train"

echo "== evaluate on the unseen houses, next to the untrained baselines"
"$BIN/eval_waypoint" --checkpoint "$OUT/train/checkpoints/best.pt" --data "$OUT/waypoints/val_unseen.h5" --out "$OUT/eval"

echo "== export to TorchScript"
"$BIN/export_torchscript" --checkpoint "$OUT/train/checkpoints/best.pt" --out "$OUT/waypoint_predictor.pt"

/usr/bin/python3 - "$OUT/eval/metrics.json" "$OUT/eval/baselines.json" <<'PY'
import json, sys
model, baselines = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
failed = [f"{name}: %Open {b['open_pct']:.2f} vs {model['open_pct']:.2f}, d_C {b['chamfer']:.3f} vs {model['chamfer']:.3f}"
          for name, b in baselines.items() if isinstance(b, dict)  # skip "protocol"
          if not (model["open_pct"] > b["open_pct"] and model["chamfer"] < b["chamfer"])]
if failed:
    sys.exit("demo: FAILED - the trained model does not beat the baselines on %Open and d_C:\n  " + "\n  ".join(failed))
print("demo: the trained model beats both baselines on %Open and d_C")
PY
echo "demo: done. Look at $OUT/pano/strip.png, $OUT/waypoints/vis/*.png, $OUT/train/loss.png, $OUT/eval/vis/*.png"
