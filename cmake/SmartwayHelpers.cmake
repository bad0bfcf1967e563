# Helpers that keep every target declaration to one line. Every executable gets the heap policy
# of lib/core/heap.h (the smartway_heap object).

# smartway_library(<name> SOURCES ... [DEPS ...] [TORCH])
#   A static library `smartway_<name>` for lib/<name>; headers are included as "<name>/foo.h".
function(smartway_library name)
  cmake_parse_arguments(ARG "TORCH" "" "SOURCES;DEPS" ${ARGN})
  set(target smartway_${name})
  if(NOT name IN_LIST SMARTWAY_LAYERS)
    message(FATAL_ERROR "lib/${name} is not a layer of lib/layers.md")
  endif()
  foreach(dep ${ARG_DEPS})
    if(dep MATCHES "^smartway_(.+)$" AND CMAKE_MATCH_1 IN_LIST SMARTWAY_LAYERS
       AND NOT CMAKE_MATCH_1 IN_LIST SMARTWAY_LAYER_USES_${name})
      message(FATAL_ERROR "smartway_${name} may not use ${dep}: lib/layers.md lets ${name} use "
                          "'${SMARTWAY_LAYER_USES_${name}}'")
    endif()
  endforeach()
  add_library(${target} STATIC ${ARG_SOURCES})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR}/lib)
  target_link_libraries(${target} PUBLIC ${ARG_DEPS})
  if(ARG_TORCH)
    smartway_use_torch(${target})
  endif()
endfunction()

# smartway_app(<name> [SOURCES ...] [DEPS ...] [TORCH]) -> build/bin/<name>, from apps/<name>.cpp
function(smartway_app name)
  cmake_parse_arguments(ARG "TORCH" "" "SOURCES;DEPS" ${ARGN})
  if(NOT ARG_SOURCES)
    set(ARG_SOURCES ${name}.cpp)
  endif()
  add_executable(${name} ${ARG_SOURCES} $<TARGET_OBJECTS:smartway_heap>)
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  if(ARG_TORCH)
    smartway_use_torch(${name})
  endif()
endfunction()

# smartway_test(<layer>/<file> [DEPS ...] [TORCH]) adds tests/<layer>/<file>_test.cpp as one
# gtest binary; ctest discovers its cases and runs them from the project root, so tests read
# ../shared/data exactly as the docs spell it.
#   LABEL: the test tier, one of unit (default), e2e (through the binaries: kill, full-disk and
#   resume runs), browser (headless chromium), parity (against Python references); `ctest -L`
#   and `scripts/test.sh --quick` (unit only) select by it.
function(smartway_test path)
  cmake_parse_arguments(ARG "TORCH" "LABEL" "DEPS" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  if(NOT ARG_LABEL MATCHES "^(unit|e2e|browser|parity)$")
    message(FATAL_ERROR "smartway_test(${path}): LABEL ${ARG_LABEL} is not unit, e2e, browser or parity")
  endif()
  string(REPLACE "/" "_" name "test_${path}")
  add_executable(${name} ${PROJECT_SOURCE_DIR}/tests/${path}_test.cpp $<TARGET_OBJECTS:smartway_heap>)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} smartway_testing GTest::gtest_main)
  # A test's own code needs no -O3 (the library it links keeps its flags): -Og halves the
  # compile of a test file (mllm_navigator_test.cpp 15.5 -> 8.4 s) and, unlike -O0, still
  # defines __OPTIMIZE__, which the shared torch PCH (built at -O3) requires.
  target_compile_options(${name} PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-Og>)
  if(ARG_TORCH)
    smartway_use_torch(${name})
  endif()
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES LABELS ${ARG_LABEL}
               ENVIRONMENT "SMARTWAY_BIN=${CMAKE_RUNTIME_OUTPUT_DIRECTORY};SMARTWAY_ROOT=${PROJECT_SOURCE_DIR}"
    DISCOVERY_TIMEOUT 60)
endfunction()

# smartway_bench(<name> [DEPS ...] [TORCH]) adds tests/bench/<name>_bench.cpp as build/bin/bench_<name>.
function(smartway_bench name)
  cmake_parse_arguments(ARG "TORCH" "" "DEPS" ${ARGN})
  add_executable(bench_${name} ${PROJECT_SOURCE_DIR}/tests/bench/${name}_bench.cpp $<TARGET_OBJECTS:smartway_heap>)
  target_link_libraries(bench_${name} PRIVATE ${ARG_DEPS} benchmark::benchmark)
  if(ARG_TORCH)
    smartway_use_torch(bench_${name})
  endif()
endfunction()

# smartway_includes_torch(<file> <out>): whether <file> includes a LibTorch header, itself or
# through the project headers it includes ("x.h" beside it, under lib/ or tests/). Memoized.
function(smartway_includes_torch file out)
  get_property(known GLOBAL PROPERTY SMARTWAY_TORCH_SCAN_${file} SET)
  if(known)
    get_property(result GLOBAL PROPERTY SMARTWAY_TORCH_SCAN_${file})
    set(${out} ${result} PARENT_SCOPE)
    return()
  endif()
  set_property(GLOBAL PROPERTY SMARTWAY_TORCH_SCAN_${file} OFF)  # cuts include cycles
  set(result OFF)
  file(STRINGS ${file} includes REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
  get_filename_component(dir ${file} DIRECTORY)
  foreach(line ${includes})
    if(line MATCHES "<(torch|ATen|c10|caffe2)/")
      if(NOT line MATCHES "caffe2/serialize/versions.h")  # constants only (lib/model/torch_archive.cpp)
        set(result ON)
        break()
      endif()
    elseif(line MATCHES "\"([^\"]+)\"")
      foreach(base ${dir} ${PROJECT_SOURCE_DIR}/lib ${PROJECT_SOURCE_DIR}/tests)
        if(EXISTS ${base}/${CMAKE_MATCH_1})
          get_filename_component(header ${base}/${CMAKE_MATCH_1} ABSOLUTE)
          smartway_includes_torch(${header} header_result)
          if(header_result)
            set(result ON)
          endif()
          break()
        endif()
      endforeach()
      if(result)
        break()
      endif()
    endif()
  endforeach()
  set_property(GLOBAL PROPERTY SMARTWAY_TORCH_SCAN_${file} ${result})
  set(${out} ${result} PARENT_SCOPE)
endfunction()

# Torch targets share one precompiled <torch/torch.h>: compiled once, reused by all of them, but
# only by the sources that include LibTorch. Loading it costs a translation unit about 10 s at
# -O3 on 2 cores even when nothing of it is used, so a torch target's other sources skip it.
function(smartway_use_torch target)
  target_link_libraries(${target} PUBLIC ${TORCH_LIBRARIES})
  target_precompile_headers(${target} REUSE_FROM smartway_torch_pch)
  get_target_property(sources ${target} SOURCES)
  get_target_property(source_dir ${target} SOURCE_DIR)
  foreach(source ${sources})
    if(source MATCHES "^\\$<")  # generator expressions: objects of other targets
      continue()
    endif()
    get_filename_component(path ${source} ABSOLUTE BASE_DIR ${source_dir})
    smartway_includes_torch(${path} includes_torch)
    if(NOT includes_torch)
      set_source_files_properties(${source} TARGET_DIRECTORY ${target} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
    endif()
  endforeach()
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "EXECUTABLE")  # LibTorch's threads follow --threads (lib/model/torch_threads.cpp)
    target_sources(${target} PRIVATE $<TARGET_OBJECTS:smartway_torch_threads>)
  endif()
endfunction()
