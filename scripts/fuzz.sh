#!/usr/bin/env bash
# Fuzzes the parsers of outside input with clang's libFuzzer (+ AddressSanitizer and UBSan):
#   scripts/fuzz.sh [--seconds N] [--runs N] [--seed N] [harness ...]   (default 60 s each, all
#   harnesses; --runs stops a harness after N executions, --seconds still caps it; --seed fixes
#   libFuzzer's random seed, so a run from the same corpus tries the same inputs: ctest's short
#   run uses --seed 1, so its verdict follows the code, not luck. Default: a new seed each run)
# Harnesses (tests/fuzz/<name>_fuzz.cpp), one per parser of outside input: reply_parser (MLLM
# replies), chat_response (OpenAI response bodies), config (YAML with --set), episodes (VLN-CE
# episode + gt JSON), nav_graph (connectivity graphs), robot_state (navigate_step's state file),
# robot_request (navigate_step --serve's request lines), waypoint_reader (HDF5 waypoint files, edited through the HDF5 API), checkpoint (checkpoints and {name: tensor} weights),
# navmesh (navmesh caches, then Detour queries on what loads).
# Seeds are tests/fuzz/corpus/<name>/; new inputs go to build-fuzz/corpus/<name>/ (not the
# repository). A crash leaves build-fuzz/<name>-crash-* and fails the script; add the input to
# the seed corpus with the fix. Only our sources are instrumented; HDF5 and LibTorch run as the
# Debian libraries (a crash inside them is reported as theirs).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=60
RUNS=-1
SEED=0  # libFuzzer's "pick one"
HARNESSES=()
while (($#)); do
  case "$1" in
    --seconds) SECONDS_EACH=$2; shift 2 ;;
    --runs) RUNS=$2; shift 2 ;;
    --seed) SEED=$2; shift 2 ;;
    *) HARNESSES+=("$1"); shift ;;
  esac
done
((${#HARNESSES[@]})) || HARNESSES=(reply_parser python_repr chat_response config episodes nav_graph robot_state robot_request waypoint_reader checkpoint navmesh)
command -v clang++ >/dev/null || { echo "fuzz: clang++ is missing (apt-get install clang)"; exit 1; }

CORE="lib/core/atomic_file.cpp lib/core/fault.cpp"
declare -A SOURCES=(
  [reply_parser]="lib/mllm/reply_parser.cpp lib/core/json_text.cpp"
  [python_repr]="lib/mllm/python_repr.cpp lib/core/json_text.cpp"
  [chat_response]="lib/llm/chat.cpp lib/core/base64.cpp lib/core/json_text.cpp"
  [config]="lib/core/config.cpp $CORE"
  [episodes]="lib/nav/episode.cpp lib/core/json_io.cpp $CORE"
  [nav_graph]="lib/data/nav_graph_io.cpp lib/core/json_io.cpp $CORE"
  [robot_state]="lib/runs/robot_state.cpp lib/core/json_io.cpp $CORE"
  [robot_request]="lib/runs/robot_state.cpp lib/core/json_io.cpp $CORE"
  [waypoint_reader]="lib/data/waypoint_store.cpp lib/data/hdf5_util.cpp lib/core/camera_rig.cpp lib/core/config.cpp $CORE"
  [checkpoint]="lib/model/checkpoint_file.cpp lib/model/weights.cpp lib/model/torch_archive.cpp lib/core/mapped_file.cpp $CORE"
  [navmesh]="lib/sim/navmesh.cpp lib/sim/scene.cpp lib/core/image.cpp lib/core/json_io.cpp lib/core/config.cpp $CORE"
)
HDF5="-L/usr/lib/x86_64-linux-gnu/hdf5/serial -lhdf5"
TORCH="-ltorch -ltorch_cpu -lc10"
declare -A LIBS=([reply_parser]="" [python_repr]="" [chat_response]="" [config]="-lyaml-cpp -lfmt" [episodes]="-lz" [nav_graph]="-lz"
                 [robot_state]="-lz" [robot_request]="-lz" [waypoint_reader]="$HDF5 -lyaml-cpp -lfmt" [checkpoint]="$TORCH -lspdlog -lfmt -lz"
                 [navmesh]="-lDetour -lRecast -lassimp -lopencv_core -lopencv_imgproc -lopencv_imgcodecs -lz -lspdlog -lfmt -lyaml-cpp")
OUT=build-fuzz
# Leaks inside third-party libraries (each entry says which and why); ours are fixed instead.
export LSAN_OPTIONS="suppressions=$PWD/tests/sanitizer/lsan.supp:print_suppressions=0"
mkdir -p "$OUT"
FLAGS="-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -I$PWD/lib"
INCLUDES="-I/usr/include/hdf5/serial -I/usr/include/torch/csrc/api/include -I/usr/include/recastnavigation -I/usr/include/opencv4"
for h in "${HARNESSES[@]}"; do
  [[ -n "${SOURCES[$h]:-}" ]] || { echo "fuzz: unknown harness $h"; exit 2; }
done
# Builds through a generated ninja file: every source is compiled once however many harnesses
# link it (json_io.cpp serves four), in parallel, and again only when it or a header it
# includes changed (clang's depfiles).
{
  echo "flags = $FLAGS $INCLUDES"
  echo "rule cxx"
  echo '  command = clang++ $flags -MD -MF $out.d -c $in -o $out'
  echo '  depfile = $out.d'
  echo '  deps = gcc'
  echo "rule link"
  echo '  command = clang++ $flags $in $libs -o $out'
  declare -A compiled=()
  for h in "${HARNESSES[@]}"; do
    objects=()
    for src in "tests/fuzz/${h}_fuzz.cpp" ${SOURCES[$h]}; do
      obj="obj/${src%.cpp}.o"
      [[ -n "${compiled[$src]:-}" ]] || echo "build $obj: cxx ../$src"
      compiled[$src]=1
      objects+=("$obj")
    done
    echo "build ${h}_fuzz: link ${objects[*]}"
    echo "  libs = ${LIBS[$h]}"
  done
} >"$OUT/build.ninja.tmp"
mv "$OUT/build.ninja.tmp" "$OUT/build.ninja"
targets=()
for h in "${HARNESSES[@]}"; do targets+=("${h}_fuzz"); done
ninja -C "$OUT" -j "$(nproc)" "${targets[@]}" >"$OUT/build.log" 2>&1 || { echo "fuzz: building failed:"; cat "$OUT/build.log"; exit 1; }
status=0
for h in "${HARNESSES[@]}"; do
  bin="$OUT/${h}_fuzz"
  mkdir -p "$OUT/corpus/$h"
  log="$OUT/$h.log"
  ok=1
  "$bin" "$OUT/corpus/$h" "tests/fuzz/corpus/$h" \
    -max_total_time="$SECONDS_EACH" -runs="$RUNS" -seed="$SEED" -max_len=65536 -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$OUT/$h-" >"$log" 2>&1 || ok=0
  used_seed=$(grep -o 'Seed: [0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")  # libFuzzer's pick when --seed is 0
  if ((ok)); then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
    took=$(grep -o 'Done [0-9]* runs in [0-9]* second' "$log" | grep -o '[0-9]* second' | grep -o '[0-9]*' || echo "?")
    echo "fuzz: $h: $runs executions in $took s (seed $used_seed), no crash"
  else
    echo "fuzz: $h FAILED (see $log; the input is $OUT/$h-{crash,leak,oom,timeout}-*; seed $used_seed)"
    tail -30 "$log"
    status=1
  fi
done
exit $status
