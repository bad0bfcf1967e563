#!/usr/bin/env bash
# Trains and evaluates the SmartWay Table III ablation rows (plus smartway_bf16: the last row
# trained with the predictor in bf16) and writes one markdown table.
#   scripts/ablation.sh [--random-init] [--epochs N] [--data DIR] [--out DIR] [--rows "ROW ..."] [--set key=value ...]
# --rows picks rows (configs/waypoint/ROW.yaml); default: all six.
# Needs data/waypoints/{train,val_unseen}.h5 (build_waypoint_data) and, unless --random-init,
# the converted encoder weights in checkpoints/ (see checkpoints/README.md).
set -euo pipefail
cd "$(dirname "$0")/.."
extra=()
data=data/waypoints
out=runs/ablation
rows="resnet50_bs64 resnet50_bs128 dinov2_bs128 dinov2_xattn smartway smartway_bf16"
while (($#)); do
  case "$1" in
    --random-init) extra+=(--set model.random_init=true); shift ;;
    --epochs) extra+=(--set "train.epochs=$2"); shift 2 ;;
    --data) data=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --rows) rows=$2; shift 2 ;;
    --set) extra+=(--set "$2"); shift 2 ;;
    *) echo "ablation.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
for row in $rows; do
  [[ -f "configs/waypoint/$row.yaml" ]] || { echo "ablation.sh: no configs/waypoint/$row.yaml" >&2; exit 2; }
done
extra+=(--set "train.train_data=$data/train.h5" --set "train.val_data=$data/val_unseen.h5")
mkdir -p "$out"
table="$out/table.md"
printf '| row | |Delta| | %%Open | %%Open(occ) | S_way | d_C | d_H | s/epoch |\n| --- | --- | --- | --- | --- | --- | --- | --- |\n' > "$table.tmp"
for row in $rows; do
  echo "== $row"
  build/bin/train_waypoint --config "configs/waypoint/$row.yaml" "${extra[@]}" --out "$out/$row"
  build/bin/eval_waypoint --checkpoint "$out/$row/checkpoints/best.pt" --data "$data/val_unseen.h5" --out "$out/$row/eval"
  /usr/bin/python3 - "$out/$row" "$row" >> "$table.tmp" <<'PY'
import json, sys
m = json.load(open(sys.argv[1] + "/eval/metrics.json"))
epochs = [json.loads(l) for l in open(sys.argv[1] + "/metrics.jsonl") if l.strip()]
per_epoch = sum(e["seconds"] for e in epochs) / max(1, len(epochs))  # training + validation
print(f"| {sys.argv[2]} | {m['num_delta_abs']:.2f} | {m['open_pct']:.2f} | {m['open_occ_pct']:.2f} | {m['wayscore']:.2f} | {m['chamfer']:.2f} | {m['hausdorff']:.2f} | {per_epoch:.1f} |")
PY
done
mv "$table.tmp" "$table"
cat "$table"
