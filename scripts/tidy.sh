#!/usr/bin/env bash
# clang-tidy with the checks of .clang-tidy over our sources in build/compile_commands.json:
#   scripts/tidy.sh [FILE ...]   (default: every .cpp of lib/, apps/ and tests/; about 20 minutes
#   on 2 cores, most of it LibTorch's headers). Exits 1 when any warning is printed.
# Not part of scripts/test.sh: too slow for every run; run it before a release.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-tidy >/dev/null || { echo "tidy: clang-tidy is missing (apt-get install clang-tidy)"; exit 1; }
[[ -f build/compile_commands.json ]] || { echo "tidy: build/compile_commands.json is missing (run scripts/build.sh)"; exit 1; }
FILES=("$@")
if ((${#FILES[@]} == 0)); then
  mapfile -t FILES < <(python3 -c '
import json, os
root = os.getcwd()
seen = set()
for c in json.load(open("build/compile_commands.json")):
    f = os.path.relpath(c["file"], root)
    if f.split("/")[0] in ("lib", "apps", "tests") and not f.startswith("tests/bench/") and f not in seen:
        seen.add(f)
        print(f)')
fi
OUT=$(mktemp)
trap 'rm -f "$OUT"' EXIT
printf '%s\n' "${FILES[@]}" | xargs -P "$(nproc)" -n 1 clang-tidy -p build --quiet >"$OUT" 2>/dev/null || true
if grep -q "warning:\|error:" "$OUT"; then
  cat "$OUT"
  echo "tidy: $(grep -c 'warning:\|error:' "$OUT") findings in ${#FILES[@]} files"
  exit 1
fi
echo "tidy: ${#FILES[@]} files, no findings"
