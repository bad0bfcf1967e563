#!/usr/bin/env bash
# Installs what is missing, builds build/ (Release) and runs the whole test suite.
#   scripts/test.sh            everything
#   scripts/test.sh -R Config  only tests matching a ctest regex (extra args go to ctest)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
cd build
ctest --output-on-failure --timeout 600 -j "$(nproc)" "$@"
