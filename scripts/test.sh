#!/usr/bin/env bash
# Installs what is missing, builds and runs the whole test suite in two stages:
#   1. build/ (Release): every test, the 10-second fuzzing runs included;
#   2. build-sanitize/ (AddressSanitizer + UBSan, scripts/build.sh --sanitize): the tests again,
#      minus SANITIZE_SKIP below (no benchmarks are built there). Any finding fails the test.
#   scripts/test.sh                        both stages
#   scripts/test.sh -R Config              stage 1 only, tests matching a ctest regex (args go to ctest)
#   SMARTWAY_SANITIZE=0 scripts/test.sh    stage 1 only
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
(cd build && ctest --output-on-failure --timeout 600 -j "$(nproc)" "$@")
if (($#)) || [[ "${SMARTWAY_SANITIZE:-1}" == 0 ]]; then exit 0; fi

# Left to stage 1 (README, Reliability): the fuzzers (already under ASan + UBSan, built by
# clang), and end-to-end runs that train or evaluate real networks for minutes, where the
# sanitizers would only slow LibTorch's own (uninstrumented) kernels.
SANITIZE_SKIP='^(Fuzz\.|ShippedConfigs\.|TrainApps\.KilledAnywhere)'
bash scripts/build.sh --sanitize
root=$PWD
export ASAN_OPTIONS="detect_leaks=1:check_initialization_order=1:strict_init_order=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$root/tests/sanitizer/lsan.supp:print_suppressions=0"
(cd build-sanitize && ctest --output-on-failure --timeout 1200 -j "$(nproc)" -E "$SANITIZE_SKIP")
