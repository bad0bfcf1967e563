#!/usr/bin/env bash
# Cost as the work grows (issue 24, item 6): for each house count, the waypoint dataset's build
# time and peak RSS, then training's peak RSS and samples/s on it (the demo's depth-only head,
# features cached in HDF5 and streamed), and eval_vln's peak RSS with 8 workers over 20 scenes.
#   scripts/scale_report.sh [COUNT ...]      (default: 20 80 320; OUT=runs/scale)
# Writes $OUT/scale.json and $OUT/scale.md. Needs the Release build (scripts/build.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${OUT:-runs/scale}
BIN=build/bin
counts=("$@")
[[ ${#counts[@]} -gt 0 ]] || counts=(20 80 320)
mkdir -p "$OUT"
: > "$OUT/scale.jsonl"

# Runs a command under GNU time; prints "seconds peak_rss_mib".
measure() {
  local log=$1; shift
  /usr/bin/time -f "%e %M" -o "$log.time" "$@" > "$log" 2>&1
  awk '{printf "%s %.1f\n", $1, $2 / 1024}' "$log.time"
}

for n in "${counts[@]}"; do
  dir="$OUT/houses_$n"
  rm -rf "$dir"  # measured from nothing: a rerun would otherwise resume the shards and the run
  echo "== $n houses"
  read -r build_s build_mib < <(measure "$dir.build.log" "$BIN/build_waypoint_data" --config configs/data/synthetic.yaml \
      --set procedural.train.count="$n" --set procedural.val_unseen.count=2 --out "$dir/data")
  samples=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['samples_per_split']['train'])" "$dir/data/metrics.json")
  read -r train_s train_mib < <(measure "$dir.train.log" "$BIN/train_waypoint" --config configs/waypoint/demo.yaml \
      --set train.train_data="$dir/data/train.h5" --set train.val_data="$dir/data/val_seen.h5" \
      --set train.epochs=2 --set train.checkpoint_every=2 --out "$dir/train")
  # Samples per second of the epochs themselves (the feature cache is built first, once).
  epoch_s=$(/usr/bin/python3 -c "import json,sys; print(sum(json.loads(l)['seconds'] for l in open(sys.argv[1])))" "$dir/train/metrics.jsonl")
  /usr/bin/python3 - "$OUT/scale.jsonl" "$n" "$samples" "$build_s" "$build_mib" "$train_s" "$train_mib" "$epoch_s" <<'PY'
import json, sys
path, n, samples, build_s, build_mib, train_s, train_mib, epoch_s = sys.argv[1:]
row = {"houses": int(n), "train_samples": int(samples), "build_s": float(build_s), "build_peak_rss_mib": float(build_mib),
       "train_s": float(train_s), "train_peak_rss_mib": float(train_mib),
       "train_samples_per_s": 2 * int(samples) / float(epoch_s)}
open(path, "a").write(json.dumps(row) + "\n")
print(row)
PY
done

echo "== eval_vln, 8 workers, 20 scenes"
first="$OUT/houses_${counts[0]}"
rm -rf "$OUT/eval_vln"
"$BIN/gen_episodes" --config configs/vln/gen_episodes.yaml --set houses.count=20 \
    --set episodes.episodes_per_scene=2 --out "$OUT/episodes" > "$OUT/gen_episodes.log" 2>&1
read -r vln_s vln_mib < <(measure "$OUT/eval_vln.log" "$BIN/eval_vln" --config configs/vln/opennav.yaml \
    --set episodes.file="$OUT/episodes/val_unseen.json.gz" --set episodes.gt_file="$OUT/episodes/val_unseen_gt.json.gz" \
    --set episodes.scenes_dir="$OUT/episodes/scenes" --set checkpoint="$first/train/checkpoints/best.pt" \
    --set navigator.type=oracle --set workers=8 --set vis_episodes=0 --out "$OUT/eval_vln")
/usr/bin/python3 - "$OUT" "$vln_s" "$vln_mib" <<'PY'
import json, sys
out, vln_s, vln_mib = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
rows = [json.loads(l) for l in open(f"{out}/scale.jsonl")]
episodes = json.load(open(f"{out}/eval_vln/metrics.json"))["num_episodes"]
report = {"rows": rows, "eval_vln": {"workers": 8, "episodes": episodes, "seconds": vln_s, "peak_rss_mib": vln_mib}}
json.dump(report, open(f"{out}/scale.json", "w"), indent=2)
md = ["| houses | train samples | build s | build peak RSS MiB | train peak RSS MiB | train samples/s |",
      "| --- | --- | --- | --- | --- | --- |"]
for r in rows:
    md.append(f"| {r['houses']} | {r['train_samples']} | {r['build_s']:.0f} | {r['build_peak_rss_mib']:.0f} | "
              f"{r['train_peak_rss_mib']:.0f} | {r['train_samples_per_s']:.0f} |")
md.append("")
md.append(f"eval_vln, 8 workers, {episodes} episodes: {vln_s:.0f} s, peak RSS {vln_mib:.0f} MiB")
open(f"{out}/scale.md", "w").write("\n".join(md) + "\n")
print("\n".join(md))
PY
