#!/usr/bin/env bash
# Configures and builds with Ninja when present. Used by test.sh and demo.sh.
#   scripts/build.sh              build/           (Release)
#   scripts/build.sh --sanitize   build-sanitize/  (ASan + UBSan + asserts at -O1 -g1, no benchmarks: -O1 and
#                                 line tables only keep the build within CI's time on 2 cores)
#   scripts/build.sh [--sanitize] --target T...   only those targets (test.sh's sanitized stage)
set -euo pipefail
cd "$(dirname "$0")/.."
dir=build
options=(-DCMAKE_BUILD_TYPE=Release)
if [[ "${1:-}" == "--sanitize" ]]; then
  shift
  dir=build-sanitize
  options=(-DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1"
           -DSMARTWAY_SANITIZE=ON -DSMARTWAY_BUILD_BENCH=OFF)
fi
# clang++ when present (scripts/install_deps.sh installs it): it compiles a source that includes
# LibTorch in about half GCC's time, because its precompiled header carries the template
# instantiations GCC redoes in every such source (README, Build time). CXX set by the user wins.
if [[ -z "${CXX:-}" ]] && command -v clang++ >/dev/null && command -v clang >/dev/null; then
  options+=(-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang)
fi
generator=()
if command -v ninja >/dev/null && [[ ! -f $dir/CMakeCache.txt || -f $dir/build.ninja ]]; then
  generator=(-G Ninja)
fi
cmake -S . -B "$dir" "${generator[@]}" "${options[@]}" >/dev/null
cmake --build "$dir" -j "$(nproc)" "$@"
