#!/usr/bin/env bash
# Trains and evaluates the SmartWay Table III ablation rows and writes one markdown table.
#   scripts/ablation.sh [--random-init] [--epochs N] [--data DIR]
# Needs data/waypoints/{train,val_unseen}.h5 (build_waypoint_data) and, unless --random-init,
# the converted encoder weights in checkpoints/ (see checkpoints/README.md).
set -euo pipefail
cd "$(dirname "$0")/.."
extra=()
data=data/waypoints
while (($#)); do
  case "$1" in
    --random-init) extra+=(--set model.random_init=true); shift ;;
    --epochs) extra+=(--set "train.epochs=$2"); shift 2 ;;
    --data) data=$2; shift 2 ;;
    *) echo "ablation.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
extra+=(--set "train.train_data=$data/train.h5" --set "train.val_data=$data/val_unseen.h5")
out=runs/ablation
mkdir -p "$out"
table="$out/table.md"
printf '| row | |Delta| | %%Open | %%Open(occ) | S_way | d_C | d_H |\n| --- | --- | --- | --- | --- | --- | --- |\n' > "$table.tmp"
for row in resnet50_bs64 resnet50_bs128 dinov2_bs128 dinov2_xattn smartway; do
  echo "== $row"
  build/bin/train_waypoint --config "configs/waypoint/$row.yaml" "${extra[@]}" --out "$out/$row"
  build/bin/eval_waypoint --checkpoint "$out/$row/checkpoints/best.pt" --data "$data/val_unseen.h5" --out "$out/$row/eval"
  /usr/bin/python3 - "$out/$row/eval/metrics.json" "$row" >> "$table.tmp" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
print(f"| {sys.argv[2]} | {m['num_delta_abs']:.2f} | {m['open_pct']:.2f} | {m['open_occ_pct']:.2f} | {m['wayscore']:.2f} | {m['chamfer']:.2f} | {m['hausdorff']:.2f} |")
PY
done
mv "$table.tmp" "$table"
cat "$table"
