include(GoogleTest)

# Test support: temp folders, paths to build/bin and ../shared, running a binary.
add_library(smartway_testing STATIC testing/support.cpp)
target_include_directories(smartway_testing PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(smartway_testing PUBLIC GTest::gtest)

# A scripted OpenAI-compatible server on loopback (cpp-httplib) for the LLM tests and benchmark.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_library(smartway_llm_server STATIC testing/llm_server.cpp)
target_include_directories(smartway_llm_server PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(smartway_llm_server PUBLIC PkgConfig::HTTPLIB nlohmann_json::nlohmann_json Threads::Threads)

# One line per test file: tests/<layer>/<file>_test.cpp.
smartway_test(core/atomic_file DEPS smartway_core)
smartway_test(core/base64 DEPS smartway_core)
smartway_test(core/camera_rig DEPS smartway_core)
smartway_test(core/config DEPS smartway_core)
smartway_test(core/cpu DEPS smartway_core)
smartway_test(core/cpu_budget DEPS smartway_core)
smartway_test(core/fault DEPS smartway_core)
smartway_test(core/geometry DEPS smartway_core)
smartway_test(core/hash DEPS smartway_core)
smartway_test(core/heap DEPS smartway_core)
smartway_test(core/mapped_file DEPS smartway_core)
smartway_test(core/json_io DEPS smartway_core)
smartway_test(core/json_text DEPS smartway_core)
smartway_test(core/jsonl DEPS smartway_core)
smartway_test(core/image DEPS smartway_core)
smartway_test(core/plot DEPS smartway_core)
smartway_test(core/polar_grid DEPS smartway_core)
smartway_test(core/progress DEPS smartway_core)
smartway_test(core/result_settings DEPS smartway_core)
smartway_test(core/run DEPS smartway_core)
smartway_test(core/thread_pool DEPS smartway_core)
smartway_test(data/apps DEPS smartway_core LABEL e2e)
smartway_test(data/baselines DEPS smartway_data)
smartway_test(data/convert_cwp DEPS smartway_data)
smartway_test(data/dataset_builder DEPS smartway_data)
smartway_test(data/nav_graph DEPS smartway_data)
smartway_test(data/targets DEPS smartway_data)
smartway_test(data/visualize DEPS smartway_data)
smartway_test(data/waypoint_store DEPS smartway_data)
smartway_test(eval/metrics_json DEPS smartway_eval)
smartway_test(eval/records DEPS smartway_eval)
smartway_test(eval/vln_metrics DEPS smartway_eval)
smartway_test(eval/waypoint_metrics DEPS smartway_eval)
smartway_test(model/checkpoint DEPS smartway_model TORCH)
smartway_test(model/encoders DEPS smartway_model TORCH LABEL parity)
smartway_test(model/int8_linear DEPS smartway_model TORCH LABEL parity)
smartway_test(model/nms DEPS smartway_model TORCH)
smartway_test(model/panorama_predictor DEPS smartway_model TORCH)
smartway_test(model/parallel DEPS smartway_model TORCH)
smartway_test(model/predictor DEPS smartway_model TORCH)
smartway_test(model/torch_archive DEPS smartway_model TORCH)
smartway_test(model/torch_threads DEPS smartway_model TORCH)
smartway_test(model/torchscript_export DEPS smartway_model TORCH)
smartway_test(model/waypoint_model DEPS smartway_model TORCH)
smartway_test(model/weights DEPS smartway_model TORCH)
smartway_test(train/apps DEPS smartway_train TORCH LABEL e2e)
smartway_test(train/distributed DEPS smartway_train TORCH LABEL e2e)
smartway_test(train/evaluation DEPS smartway_train TORCH)
smartway_test(train/feature_cache DEPS smartway_train TORCH)
smartway_test(train/loss DEPS smartway_train TORCH)
smartway_test(train/trainer DEPS smartway_train TORCH LABEL e2e)
smartway_test(llm/chat DEPS smartway_llm)
smartway_test(llm/client DEPS smartway_llm smartway_llm_server)
smartway_test(llm/response_cache DEPS smartway_llm)
smartway_test(nav/episode DEPS smartway_nav TORCH)
smartway_test(nav/episode_generator DEPS smartway_nav TORCH)
smartway_test(nav/navigator DEPS smartway_nav TORCH)
smartway_test(nav/navigator_registry DEPS smartway_nav TORCH)
smartway_test(nav/runner DEPS smartway_nav TORCH)
smartway_test(nav/scene_assets DEPS smartway_nav TORCH)
smartway_test(nav/tagger DEPS smartway_nav TORCH)
smartway_test(nav/turns DEPS smartway_nav TORCH)
smartway_test(mllm/mllm_navigator DEPS smartway_runs smartway_llm_server TORCH)
smartway_test(mllm/prompt DEPS smartway_mllm TORCH)
smartway_test(mllm/python_repr DEPS smartway_mllm TORCH)
smartway_test(mllm/reply_parser DEPS smartway_mllm TORCH)
smartway_test(mllm/smartway_prompt DEPS smartway_mllm TORCH)
smartway_test(runs/apps DEPS smartway_runs smartway_llm_server TORCH LABEL e2e)
smartway_test(runs/navigators DEPS smartway_runs TORCH)
smartway_test(runs/robot_state DEPS smartway_runs TORCH)
smartway_test(runs/robot_step DEPS smartway_runs smartway_llm_server TORCH)
smartway_test(runs/top_down DEPS smartway_runs TORCH)
smartway_test(runs/vln_evaluation DEPS smartway_runs TORCH)
smartway_test(sim/agent DEPS smartway_sim)
smartway_test(sim/apps DEPS smartway_core LABEL e2e)
smartway_test(sim/house_generator DEPS smartway_sim)
smartway_test(sim/navmesh DEPS smartway_sim)
smartway_test(sim/renderer DEPS smartway_sim)
smartway_test(sim/scene DEPS smartway_sim)
smartway_test(report/report DEPS smartway_report smartway_runs smartway_llm_server TORCH LABEL browser)
smartway_test(layers/functions DEPS smartway_core)
smartway_test(layers/includes DEPS smartway_core)
smartway_test(smoke/shipped_configs DEPS smartway_core LABEL e2e)

# The parsers of outside input under libFuzzer (+ ASan, UBSan), 10 s each from a fixed seed (a
# reproducible gate: the same inputs each run from a clean clone); scripts/fuzz.sh runs them
# longer with new seeds. The corpus it grows stays in build-fuzz/.
find_program(SMARTWAY_CLANGXX clang++)
if(SMARTWAY_CLANGXX)
  # --runs as the README's long run gives it; the 10 s cap ends every harness first.
  add_test(NAME Fuzz.ParsersSurviveShortRuns COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh --seconds 10 --runs 1000000 --seed 1
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # From a clean clone it first compiles the nine harnesses (about 4 minutes on 2 cores, one
  # clang++ per core); a high COST makes ctest start it first, beside the other tests, instead
  # of alone at the end.
  set_tests_properties(Fuzz.ParsersSurviveShortRuns PROPERTIES TIMEOUT 1500 COST 100000 LABELS fuzz)
endif()

# The binary fuzz seeds (tests/fuzz/corpus/checkpoint), written by the real writers
# (build/bin/make_fuzz_seeds tests/fuzz/corpus); the test fails when the committed seeds are not
# what today's writers write, byte for byte.
add_executable(make_fuzz_seeds ${PROJECT_SOURCE_DIR}/tests/fuzz/make_seeds.cpp $<TARGET_OBJECTS:smartway_heap>)
target_link_libraries(make_fuzz_seeds PRIVATE smartway_data smartway_model)
smartway_use_torch(make_fuzz_seeds)
add_test(NAME FuzzSeeds.TheCommittedSeedsAreWhatTheWritersWrite
         COMMAND bash -c "dir=$(mktemp -d) && mkdir -p $dir/checkpoint && $<TARGET_FILE:make_fuzz_seeds> $dir >/dev/null && \
                          for f in tensor_dict.pt checkpoint.pt; do cmp $dir/checkpoint/$f ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/checkpoint/$f || exit 1; done; \
                          rm -rf $dir")
set_tests_properties(FuzzSeeds.TheCommittedSeedsAreWhatTheWritersWrite PROPERTIES LABELS fuzz)

# Every C++ file as .clang-format writes it (scripts/format.sh fixes them).
add_test(NAME Format.EveryCppFileIsFormatted COMMAND ${PROJECT_SOURCE_DIR}/scripts/format.sh --check
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(Format.EveryCppFileIsFormatted PROPERTIES LABELS unit)

# scripts/tidy.sh as the README runs it, on a source without LibTorch and a test file (the whole
# tree takes about 20 minutes: a local check, README "Static analysis").
add_test(NAME Tidy.TwoSourcesHaveNoFindings
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/tidy.sh -p ${CMAKE_BINARY_DIR} lib/core/base64.cpp tests/core/json_io_test.cpp
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(Tidy.TwoSourcesHaveNoFindings PROPERTIES LABELS unit)

# scripts/scene_memory.sh as the README runs it, for one worker count (about 15 s): its table
# holds that run, over all 40 episodes of the 20 textured houses, and the measured peak.
add_test(NAME Scripts.SceneMemoryMeasuresARun
         COMMAND bash -c "dir=$(mktemp -d) && OUT=$dir BIN=${CMAKE_BINARY_DIR}/bin scripts/scene_memory.sh 1 >/dev/null && \
                          /usr/bin/python3 -c \"import json,sys; r=json.load(open(sys.argv[1]))['rows']; \
                          assert [x['workers'] for x in r] == [1] and r[0]['episodes'] == 40 and r[0]['peak_rss_mib'] > 100, r\" $dir/scene_memory.json && \
                          rm -rf $dir"
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(Scripts.SceneMemoryMeasuresARun PROPERTIES LABELS e2e)

if(SMARTWAY_BUILD_BENCH)
  add_subdirectory(bench)
endif()
