#!/usr/bin/env bash
# Installs what is missing, builds and runs the whole test suite in two stages:
#   1. build/ (Release): every test, the 10-second fuzzing runs included;
#   2. build-sanitize/ (AddressSanitizer + UBSan, scripts/build.sh --sanitize): the tests again,
#      minus SANITIZE_SKIP below (no benchmarks are built there). Any finding fails the test.
#   scripts/test.sh                        both stages
#   scripts/test.sh --quick                stage 1, unit tests only (ctest -L unit; labels: unit,
#                                          e2e, browser, parity, fuzz; cmake/SmartwayHelpers.cmake)
#   scripts/test.sh -R Config              stage 1 only, tests matching a ctest regex (args go to ctest)
#   SMARTWAY_SANITIZE=0 scripts/test.sh    stage 1 only
#   SMARTWAY_RELEASE=0 scripts/test.sh     stage 2 only
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
if [[ "${1:-}" == "--quick" ]]; then
  shift
  bash scripts/build.sh
  (cd build && ctest --output-on-failure --timeout 600 -j "$(nproc)" -L '^unit$' "$@")
  exit 0
fi
if [[ "${SMARTWAY_RELEASE:-1}" != 0 ]]; then
  bash scripts/build.sh
  (cd build && ctest --output-on-failure --timeout 600 -j "$(nproc)" "$@")
fi
if (($#)) || [[ "${SMARTWAY_SANITIZE:-1}" == 0 ]]; then exit 0; fi

# Left to stage 1 (README, Reliability): the fuzzers (already under ASan + UBSan, built by
# clang) and the committed-seed check, and the tests whose time goes to LibTorch's own
# (uninstrumented) kernels: training runs (TrainApps, Trainer, Distributed), waypoint evaluation
# runs (Evaluation), encoder and predictor numerics (Encoders, Predictor, WaypointModel, the
# traced SmartWay of TorchScriptExport), the robot-camera chain through train_waypoint
# (NavApps.OneInputRule...), the smoke configs and the benchmark scripts (Scripts.: a measurement,
# whose eval_vln runs the tests above already cover).
# Their binaries are not built there either; the sanitized stage keeps everything that parses
# outside input or owns raw memory (HDF5, feature caches, checkpoints, pickles, navmesh tiles,
# renderer, JSON, the LLM client, episodes, the runner and eval_vln).
SANITIZE_SKIP='^(Fuzz\.|FuzzSeeds\.|Scripts\.|ShippedConfigs\.|TrainApps\.|Trainer\.|Distributed\.|Encoders\.|TorchScriptExport\.|Evaluation\.|Predictor\.|WaypointModel\.|NavApps\.OneInputRule)'
SANITIZE_SKIP_BINARIES=(test_train_apps test_train_distributed test_train_trainer test_train_evaluation test_model_encoders
                        test_model_torchscript_export
                        test_model_predictor test_model_waypoint_model test_smoke_shipped_configs
                        train_waypoint eval_waypoint export_torchscript)
targets=()
for t in $(sed -n 's|^smartway_test(\([^ )]*\).*|test_\1|p' tests/CMakeLists.txt | tr / _) apps/*.cpp; do
  t=$(basename "$t" .cpp)
  [[ " ${SANITIZE_SKIP_BINARIES[*]} " == *" $t "* ]] || targets+=("$t")
done
bash scripts/build.sh --sanitize --target "${targets[@]}"
root=$PWD
export ASAN_OPTIONS="detect_leaks=1:check_initialization_order=1:strict_init_order=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$root/tests/sanitizer/lsan.supp:print_suppressions=0"
# Test binaries left unbuilt register a *_NOT_BUILT placeholder test: skipped too.
(cd build-sanitize && ctest --output-on-failure --timeout 1200 -j "$(nproc)" -E "$SANITIZE_SKIP|_NOT_BUILT\$")
