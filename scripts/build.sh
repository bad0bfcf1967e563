#!/usr/bin/env bash
# Configures and builds build/ (Release) with Ninja when present. Used by test.sh and demo.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
generator=()
if command -v ninja >/dev/null && [[ ! -f build/CMakeCache.txt || -f build/build.ninja ]]; then
  generator=(-G Ninja)
fi
cmake -S . -B build "${generator[@]}" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc)"
