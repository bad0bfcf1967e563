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
: > "$OUT/commands.jsonl"

# Runs one stage and records its command and wall time in $OUT/commands.jsonl (the report's
# "what ran" table: the exact command that reproduces each number).
stage() {
  local name=$1; shift
  local t0; t0=$(date +%s.%N)
  "$@"
  /usr/bin/python3 - "$OUT/commands.jsonl" "$name" "$t0" "$(date +%s.%N)" "$@" <<'PY'
import json, shlex, sys
path, name, t0, t1, cmd = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), sys.argv[5:]
with open(path, "a") as f:
    f.write(json.dumps({"stage": name, "command": " ".join(shlex.quote(c) for c in cmd), "seconds": round(t1 - t0, 2)}) + "\n")
PY
}

echo "== toolkit"
stage "toolkit" "$BIN/smartway_info" --config configs/smoke/smartway_info.yaml --out "$OUT/info"

echo "== procedural houses"
stage "procedural houses" "$BIN/gen_scenes" --config configs/sim/houses.yaml --count 4 --seed 100 --out "$OUT/houses"

echo "== a panorama in the first house's first room"
point=$(python3 -c "import json,sys; p=json.load(open(sys.argv[1]))['rooms'][0]['navigable_point']; print(','.join(map(str,p)))" "$OUT/houses/house_000100.json")
stage "panorama" "$BIN/render_pano" --scene "$OUT/houses/house_000100.glb" --position="$point" --heading 0 --out "$OUT/pano"
echo "demo: houses in $OUT/houses (*.glb open in any glTF viewer)"

echo "== the waypoint dataset: 16 train + 4 unseen houses (graphs, renders, heatmaps, obstacle maps, occupancy)"
stage "waypoint data" "$BIN/build_waypoint_data" --config configs/data/synthetic.yaml \
    --set procedural.train.count=16 --set procedural.val_unseen.count=4 \
    --out "$OUT/waypoints"

echo "== train the waypoint predictor (configs/waypoint/demo.yaml)"
stage "train" "$BIN/train_waypoint" --config configs/waypoint/demo.yaml \
    --set train.train_data="$OUT/waypoints/train.h5" --set train.val_data="$OUT/waypoints/val_seen.h5" \
    --out "$OUT/train"

echo "== evaluate on the unseen houses, next to the untrained baselines"
stage "eval_waypoint" "$BIN/eval_waypoint" --checkpoint "$OUT/train/checkpoints/best.pt" --data "$OUT/waypoints/val_unseen.h5" --out "$OUT/eval"

echo "== export to TorchScript"
stage "export" "$BIN/export_torchscript" --checkpoint "$OUT/train/checkpoints/best.pt" --out "$OUT/waypoint_predictor.pt"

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
echo "== navigation episodes in 4 unseen houses (seeds 900+)"
stage "gen_episodes" "$BIN/gen_episodes" --config configs/vln/gen_episodes.yaml --set houses.count=4 --out "$OUT/episodes"

# The default navigator: the MLLM one when a key or a server is configured, else the landmark
# heuristic. SMARTWAY_VLN_CONFIG=configs/vln/mllm_local.yaml (a local server) or OPENAI_API_KEY
# (GPT-4o, configs/vln/mllm.yaml) select it.
DEFAULT_CONFIG=configs/vln/opennav.yaml
DEFAULT_NAV=landmark
if [[ -n "${SMARTWAY_VLN_CONFIG:-}" ]]; then DEFAULT_CONFIG=$SMARTWAY_VLN_CONFIG; DEFAULT_NAV=mllm
elif [[ -n "${OPENAI_API_KEY:-}" ]]; then DEFAULT_CONFIG=configs/vln/mllm.yaml; DEFAULT_NAV=mllm; fi
echo "demo: default navigator: $DEFAULT_NAV ($DEFAULT_CONFIG)"
# Each demo run evaluates afresh: a rerun after retraining (or after an update) would otherwise
# resume the old folder, which eval_vln refuses under other settings (result_settings.json).
vln() {  # vln <name> <config> <navigator> <candidates> <protocol> [--set ...]
  rm -rf "$OUT/vln/$1"
  stage "eval_vln $1" "$BIN/eval_vln" --config "$2" --set navigator.type="$3" --set vln.candidates="$4" \
      --set vln.protocol="$5" "${@:6}" --set checkpoint="$OUT/train/checkpoints/best.pt" \
      --set episodes.file="$OUT/episodes/val_unseen.json.gz" --set episodes.gt_file="$OUT/episodes/val_unseen_gt.json.gz" \
      --set episodes.scenes_dir="$OUT/episodes/scenes" --set vis_episodes=8 --out "$OUT/vln/$1"
}
echo "== eval_vln, zero-shot protocol (opennav, 6 navigator steps): navigators on the trained predictor's candidates"
vln oracle_predicted configs/vln/opennav.yaml oracle predicted opennav
vln random_predicted configs/vln/opennav.yaml random predicted opennav
vln "${DEFAULT_NAV}_predicted" "$DEFAULT_CONFIG" "$DEFAULT_NAV" predicted opennav
vln oracle_uniform configs/vln/opennav.yaml oracle uniform opennav
vln oracle_free_space configs/vln/opennav.yaml oracle free_space opennav
vln oracle_graph configs/vln/opennav.yaml oracle graph opennav
# SmartWay's own rules (configs/vln/smartway.yaml: STOP from the third decision and needed for
# success, 20 env steps, NE / OSR at the move ends); the MLLM navigator with SmartWay's prompt
# style when a key is set.
echo "== eval_vln, SmartWay protocol (smartway, 20 env steps)"
SW_CONFIG=configs/vln/opennav.yaml
SW_SETS=(--set vln.max_navigator_steps=20)
if [[ -n "${SMARTWAY_VLN_CONFIG:-}" ]]; then SW_CONFIG=$SMARTWAY_VLN_CONFIG
  SW_SETS+=(--set navigator.style=smartway --set navigator.prompts=configs/prompts/smartway)
elif [[ -n "${OPENAI_API_KEY:-}" ]]; then SW_CONFIG=configs/vln/smartway.yaml; fi
vln smartway_oracle_predicted configs/vln/opennav.yaml oracle predicted smartway --set vln.max_navigator_steps=20
vln "smartway_${DEFAULT_NAV}_predicted" "$SW_CONFIG" "$DEFAULT_NAV" predicted smartway "${SW_SETS[@]}"
# The candidates' quality: the oracle under VLN-CE's own protocol (STOP inside 3 m, 500 low-level
# actions), where a 6-step budget does not reward long hops over navigable ones.
echo "== eval_vln, VLN-CE protocol: the oracle on trained, untrained and graph candidates"
vln vlnce_oracle_predicted configs/vln/opennav.yaml oracle predicted vlnce
vln vlnce_oracle_uniform configs/vln/opennav.yaml oracle uniform vlnce
vln vlnce_oracle_free_space configs/vln/opennav.yaml oracle free_space vlnce
vln vlnce_oracle_graph configs/vln/opennav.yaml oracle graph vlnce

/usr/bin/python3 - "$OUT/vln" <<'PY'
import json, sys
sr = {name: json.load(open(f"{sys.argv[1]}/vlnce_oracle_{name}/metrics.json"))["SR"] for name in
      ("predicted", "uniform", "free_space")}
failed = [f"{n}: SR {sr[n]:.1f} vs trained {sr['predicted']:.1f}" for n in ("uniform", "free_space")
          if not sr["predicted"] > sr[n]]
if failed:
    sys.exit("demo: FAILED - the oracle's SR on the trained candidates is not above the untrained ones (VLN-CE protocol):\n  "
             + "\n  ".join(failed))
print(f"demo: the oracle reaches SR {sr['predicted']:.1f} on the trained candidates, "
      f"{sr['uniform']:.1f} (uniform) / {sr['free_space']:.1f} (free space) on the untrained ones (VLN-CE protocol)")
PY

# The TurtleBot 4 / OAK-D Pro (paper Table IV): a predictor trained on the robot camera's own
# renders (configs/data/turtlebot.yaml, configs/waypoint/turtlebot.yaml), its waypoints on
# TurtleBot-rig unseen houses next to the baselines and to the habitat predictor across rigs,
# then the robot protocol (configs/vln/robot.yaml) on multi-room episodes.
echo "== the TurtleBot camera: waypoint data, a robot-matched predictor, its evaluation"
stage "waypoint data (turtlebot)" "$BIN/build_waypoint_data" --config configs/data/turtlebot.yaml \
    --set procedural.train.count=16 --set procedural.val_unseen.count=4 --out "$OUT/waypoints_turtlebot"
stage "train (turtlebot)" "$BIN/train_waypoint" --config configs/waypoint/turtlebot.yaml \
    --set train.train_data="$OUT/waypoints_turtlebot/train.h5" --set train.val_data="$OUT/waypoints_turtlebot/val_seen.h5" \
    --out "$OUT/train_turtlebot"
stage "eval_waypoint (turtlebot)" "$BIN/eval_waypoint" --checkpoint "$OUT/train_turtlebot/checkpoints/best.pt" \
    --data "$OUT/waypoints_turtlebot/val_unseen.h5" --out "$OUT/eval_turtlebot"
stage "eval_waypoint (turtlebot, habitat predictor)" "$BIN/eval_waypoint" --checkpoint "$OUT/train/checkpoints/best.pt" \
    --data "$OUT/waypoints_turtlebot/val_unseen.h5" --out "$OUT/eval_turtlebot_habitat_predictor"
stage "gen_episodes (robot)" "$BIN/gen_episodes" --config configs/vln/gen_episodes.yaml --min-rooms-crossed 2 \
    --set houses.count=4 --set episodes.episodes_per_scene=7 --out "$OUT/episodes_robot"
robot() {  # robot <name> <config> <navigator> <candidates> <checkpoint> [--set ...]
  rm -rf "$OUT/vln/$1"
  stage "eval_vln $1" "$BIN/eval_vln" --config "$2" --set navigator.type="$3" --set vln.candidates="$4" \
      --set checkpoint="$5" "${@:6}" --set episodes.file="$OUT/episodes_robot/val_unseen.json.gz" \
      --set episodes.gt_file="$OUT/episodes_robot/val_unseen_gt.json.gz" \
      --set episodes.scenes_dir="$OUT/episodes_robot/scenes" --set vis_episodes=4 --out "$OUT/vln/$1"
}
ROBOT_CKPT="$OUT/train_turtlebot/checkpoints/best.pt"
ROBOT_CONFIG=configs/vln/robot.yaml
# Table IV's navigator: the MLLM one with GPT-4o (configs/vln/robot_mllm.yaml) when a key is set,
# or SMARTWAY_ROBOT_VLN_CONFIG (e.g. a copy of robot_mllm.yaml with llm: {include: ../llm/local.yaml});
# else the landmark heuristic.
ROBOT_NAV=landmark
ROBOT_NAV_CONFIG=$ROBOT_CONFIG
if [[ -n "${SMARTWAY_ROBOT_VLN_CONFIG:-}" ]]; then ROBOT_NAV=mllm; ROBOT_NAV_CONFIG=$SMARTWAY_ROBOT_VLN_CONFIG
elif [[ -n "${OPENAI_API_KEY:-}" ]]; then ROBOT_NAV=mllm; ROBOT_NAV_CONFIG=configs/vln/robot_mllm.yaml; fi
echo "== eval_vln, robot protocol (configs/vln/robot.yaml): the oracle on each candidate source"
robot robot_oracle_predicted "$ROBOT_CONFIG" oracle predicted "$ROBOT_CKPT"
robot robot_oracle_habitat_predictor "$ROBOT_CONFIG" oracle predicted "$OUT/train/checkpoints/best.pt"
robot robot_oracle_free_space "$ROBOT_CONFIG" oracle free_space "$ROBOT_CKPT"
robot robot_oracle_graph "$ROBOT_CONFIG" oracle graph "$ROBOT_CKPT"
# The landmark navigator never backtracks (lib/nav/navigator.cpp says why): offline, Table IV
# has its one row; the MLLM navigator gives both.
if [[ $ROBOT_NAV == mllm ]]; then
  echo "== eval_vln, robot protocol, Table IV: the MLLM navigator with and without backtracking"
  robot robot_mllm_backtrack "$ROBOT_NAV_CONFIG" mllm predicted "$ROBOT_CKPT" --set navigator.backtrack=last
  robot robot_mllm_no_backtrack "$ROBOT_NAV_CONFIG" mllm predicted "$ROBOT_CKPT" --set navigator.backtrack=off
else
  echo "== eval_vln, robot protocol, Table IV: the landmark navigator (no backtracking)"
  robot robot_landmark_no_backtrack "$ROBOT_CONFIG" landmark predicted "$ROBOT_CKPT"
fi
/usr/bin/python3 - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
wp = {name: json.load(open(f"{out}/eval_turtlebot/{name}.json")) for name in ("metrics", "baselines")}
m, b = wp["metrics"], wp["baselines"]
sr = {name: json.load(open(f"{out}/vln/robot_oracle_{name}/metrics.json"))["SR"] for name in
      ("predicted", "habitat_predictor", "free_space", "graph")}
print(f"demo: TurtleBot camera, unseen houses: robot-matched predictor %Open {m['open_pct']:.1f} d_C {m['chamfer']:.2f}; "
      f"free space %Open {b['free_space']['open_pct']:.1f} d_C {b['free_space']['chamfer']:.2f}; "
      f"uniform %Open {b['uniform_prior']['open_pct']:.1f} d_C {b['uniform_prior']['chamfer']:.2f}")
print("demo: robot protocol, oracle SR: " + ", ".join(f"{k} {v:.0f}" for k, v in sr.items()))
PY

echo "== the report"
"$BIN/make_report" --run "$OUT"
echo "demo: done. Open $OUT/report.html in a browser ($OUT/report.md for terminals)."
