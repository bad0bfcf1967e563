#!/usr/bin/env bash
# eval_vln's time and peak RSS over many scenes whose textures are MP3D-sized (README
# "Benchmarks", eval_vln's memory over many scenes): 20 procedural houses, 2 oracle episodes
# each on graph candidates, the episode file shuffled so scenes interleave (as the Open-Nav 100
# do), and each house's textures replaced by one 4096 x 4096 PNG (48 MiB decoded).
#   scripts/scene_memory.sh [WORKERS ...]   (default: 1 2 8; OUT=runs/scene_memory, BIN=build/bin)
# Writes $OUT/scene_memory.json and $OUT/scene_memory.md. BIN may point at another build to
# compare two commits on the same scenes.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${OUT:-runs/scene_memory}
BIN=${BIN:-build/bin}
workers=("$@")
[[ ${#workers[@]} -gt 0 ]] || workers=(1 2 8)
rm -rf "$OUT"
mkdir -p "$OUT"

"$BIN/gen_episodes" --config configs/vln/gen_episodes.yaml --set houses.count=20 \
    --set episodes.episodes_per_scene=2 --out "$OUT/episodes" > "$OUT/gen_episodes.log" 2>&1
/usr/bin/python3 - "$OUT/episodes" <<'PY'
import glob, gzip, json, random, struct, sys, zlib
import numpy as np
folder = sys.argv[1]
d = json.load(gzip.open(f"{folder}/val_unseen.json.gz"))
random.Random(0).shuffle(d["episodes"])
json.dump(d, gzip.open(f"{folder}/shuffled.json.gz", "wt"))
# One 4096 x 4096 RGB PNG: a pattern that compresses well on disk and decodes to 48 MiB.
n = 4096
y, x = np.mgrid[0:n, 0:n]
img = np.stack([x % 256, y % 256, (x + y) % 256], -1).astype(np.uint8)
raw = b"".join(b"\x00" + img[r].tobytes() for r in range(n))
def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", n, n, 8, 2, 0, 0, 0))
       + chunk(b"IDAT", zlib.compress(raw, 1)) + chunk(b"IEND", b""))
# Each .glb (a JSON chunk, then a BIN chunk): every image points at the big PNG, appended to BIN.
for path in glob.glob(f"{folder}/scenes/*.glb"):
    b = open(path, "rb").read()
    json_len = struct.unpack_from("<I", b, 12)[0]
    gltf = json.loads(b[20:20 + json_len])
    bin_len = struct.unpack_from("<I", b, 20 + json_len)[0]
    data = bytearray(b[28 + json_len:28 + json_len + bin_len])
    for image in gltf.get("images", []):
        data += b"\x00" * (-len(data) % 4)
        gltf["bufferViews"].append({"buffer": 0, "byteOffset": len(data), "byteLength": len(png)})
        data += png
        image["bufferView"] = len(gltf["bufferViews"]) - 1
    data += b"\x00" * (-len(data) % 4)
    gltf["buffers"][0]["byteLength"] = len(data)
    text = json.dumps(gltf).encode()
    text += b" " * (-len(text) % 4)
    open(path, "wb").write(struct.pack("<III", 0x46546C67, 2, 28 + len(text) + len(data))
                           + struct.pack("<I", len(text)) + b"JSON" + text
                           + struct.pack("<I", len(data)) + b"BIN\x00" + bytes(data))
PY

: > "$OUT/scene_memory.jsonl"
for w in "${workers[@]}"; do
  run="$OUT/run_workers_$w"
  /usr/bin/time -f "%e %M" -o "$run.time" "$BIN/eval_vln" --config configs/vln/opennav.yaml \
      --set episodes.file="$OUT/episodes/shuffled.json.gz" \
      --set episodes.gt_file="$OUT/episodes/val_unseen_gt.json.gz" \
      --set episodes.scenes_dir="$OUT/episodes/scenes" --set vln.candidates=graph --set checkpoint= \
      --set navigator.type=oracle --set workers="$w" --set vis_episodes=0 --out "$run" > "$run.log" 2>&1
  /usr/bin/python3 - "$run" "$w" "$OUT/scene_memory.jsonl" <<'PY'
import json, sys
run, workers, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
seconds, kib = open(run + ".time").read().split()
m = json.load(open(run + "/metrics.json"))
row = {"workers": workers, "seconds": float(seconds), "peak_rss_mib": int(kib) / 1024,
       "episodes": m["num_episodes"], "SR": m["SR"], "SPL": m["SPL"]}
open(out, "a").write(json.dumps(row) + "\n")
PY
done
/usr/bin/python3 - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
rows = [json.loads(l) for l in open(f"{out}/scene_memory.jsonl")]
json.dump({"scenes": 20, "rows": rows}, open(f"{out}/scene_memory.json", "w"), indent=2)
md = ["| workers | seconds | peak RSS MiB | episodes | SR | SPL |", "| --- | --- | --- | --- | --- | --- |"]
md += [f"| {r['workers']} | {r['seconds']:.1f} | {r['peak_rss_mib']:.0f} | {r['episodes']} | "
       f"{r['SR']:.1f} | {r['SPL']:.2f} |" for r in rows]
open(f"{out}/scene_memory.md", "w").write("\n".join(md) + "\n")
print("\n".join(md))
PY
