#!/usr/bin/env bash
# clang-tidy with the checks of .clang-tidy over our sources in build/compile_commands.json:
#   scripts/tidy.sh [-p BUILD_DIR] [FILE ...]   (BUILD_DIR: where compile_commands.json is,
#   default build/; FILE default: every .cpp of lib/, apps/ and tests/, about 20 minutes on 2
#   cores, most of it LibTorch's headers; FILEs relative to the repository root). Exits 1 when
#   clang-tidy prints a finding or fails.
# The whole run is not part of scripts/test.sh (too slow for every run; run it before a release);
# ctest's Tidy.TwoSourcesHaveNoFindings runs it on two files.
set -euo pipefail
BUILD_DIR=build
if [[ ${1:-} == -p ]]; then BUILD_DIR=$(realpath -m "$2"); shift 2; fi
cd "$(dirname "$0")/.."
command -v clang-tidy >/dev/null || { echo "tidy: clang-tidy is missing (apt-get install clang-tidy)"; exit 1; }
[[ -f $BUILD_DIR/compile_commands.json ]] || { echo "tidy: $BUILD_DIR/compile_commands.json is missing (run scripts/build.sh)"; exit 1; }
FILES=("$@")
if ((${#FILES[@]} == 0)); then
  mapfile -t FILES < <(python3 -c '
import json, os, sys
root = os.getcwd()
seen = set()
for c in json.load(open(sys.argv[1] + "/compile_commands.json")):
    f = os.path.relpath(c["file"], root)
    if f.split("/")[0] in ("lib", "apps", "tests") and not f.startswith("tests/bench/") and f not in seen:
        seen.add(f)
        print(f)' "$BUILD_DIR")
fi
OUT=$(mktemp) ERR=$(mktemp)
trap 'rm -f "$OUT" "$ERR"' EXIT
# clang-tidy exits 0 with warnings and non-zero when it cannot compile a file or crashes; its
# stderr (the "N warnings generated" counts of the headers it skips) is shown only then.
rc=0
printf '%s\n' "${FILES[@]}" | xargs -P "$(nproc)" -n 1 clang-tidy -p "$BUILD_DIR" --quiet >"$OUT" 2>"$ERR" || rc=$?
if ((rc != 0)); then
  cat "$OUT" "$ERR"
  echo "tidy: clang-tidy failed (xargs exit $rc)"
  exit 1
fi
if grep -q "warning:\|error:" "$OUT"; then
  cat "$OUT"
  echo "tidy: $(grep -c 'warning:\|error:' "$OUT") findings in ${#FILES[@]} files"
  exit 1
fi
echo "tidy: ${#FILES[@]} files, no findings"
