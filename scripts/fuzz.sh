#!/usr/bin/env bash
# Fuzzes the parsers of outside input with clang's libFuzzer (+ AddressSanitizer and UBSan):
#   scripts/fuzz.sh [--seconds N] [harness ...]     (default 60 s each, all harnesses)
# Harnesses (tests/fuzz/<name>_fuzz.cpp): reply_parser (MLLM replies), chat_response (OpenAI
# response bodies), config (YAML with --set), episodes (VLN-CE episode + gt JSON). Seeds are
# tests/fuzz/corpus/<name>/; new inputs go to build-fuzz/corpus/<name>/ (not the repository). A
# crash leaves build-fuzz/crash-* and fails the script; add the input to the seed corpus with the fix.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=60
HARNESSES=()
while (($#)); do
  case "$1" in
    --seconds) SECONDS_EACH=$2; shift 2 ;;
    *) HARNESSES+=("$1"); shift ;;
  esac
done
((${#HARNESSES[@]})) || HARNESSES=(reply_parser chat_response config episodes)
command -v clang++ >/dev/null || { echo "fuzz: clang++ is missing (apt-get install clang)"; exit 1; }

declare -A SOURCES=(
  [reply_parser]="lib/nav/reply_parser.cpp"
  [chat_response]="lib/llm/chat.cpp lib/core/base64.cpp"
  [config]="lib/core/config.cpp lib/core/atomic_file.cpp"
  [episodes]="lib/nav/episode.cpp lib/core/json_io.cpp lib/core/atomic_file.cpp"
)
declare -A LIBS=([reply_parser]="" [chat_response]="" [config]="-lyaml-cpp -lfmt" [episodes]="-lz")
OUT=build-fuzz
mkdir -p "$OUT"
FLAGS="-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -Ilib"
status=0
for h in "${HARNESSES[@]}"; do
  [[ -n "${SOURCES[$h]:-}" ]] || { echo "fuzz: unknown harness $h"; exit 2; }
  bin="$OUT/${h}_fuzz"
  # shellcheck disable=SC2086
  clang++ $FLAGS "tests/fuzz/${h}_fuzz.cpp" ${SOURCES[$h]} ${LIBS[$h]} -o "$bin"
  mkdir -p "$OUT/corpus/$h"
  log="$OUT/$h.log"
  if "$bin" "$OUT/corpus/$h" "tests/fuzz/corpus/$h" -max_total_time="$SECONDS_EACH" -max_len=65536 -timeout=10 \
       -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$OUT/$h-" >"$log" 2>&1; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
    echo "fuzz: $h: $runs executions in ${SECONDS_EACH} s, no crash"
  else
    echo "fuzz: $h FAILED (see $log; the input is $OUT/$h-crash-*)"
    tail -30 "$log"
    status=1
  fi
done
exit $status
