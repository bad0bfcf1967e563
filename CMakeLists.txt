cmake_minimum_required(VERSION 3.22)
project(smartway_cpp VERSION 0.1.0 LANGUAGES CXX C)

# SmartWay C++: zero-shot VLN-CE toolkit. One static library per subsystem under lib/,
# one binary per app under apps/, every binary in build/bin/.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# No explicit -fPIC/-fPIE: Debian's gcc and clang build PIE by default, and one setting for
# libraries and executables lets them all reuse the one torch precompiled header.
set(CMAKE_POSITION_INDEPENDENT_CODE OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(SMARTWAY_BUILD_TESTS "Build unit tests" ON)
option(SMARTWAY_BUILD_BENCH "Build Google Benchmark binaries" ON)
# AddressSanitizer + UndefinedBehaviorSanitizer on everything we compile (scripts/build.sh
# --sanitize builds build-sanitize/ with it). Any UB finding aborts, so a test cannot pass over one.
option(SMARTWAY_SANITIZE "Build with ASan + UBSan" OFF)

# ccache: the PCH needs the sloppiness settings or every torch object misses the cache.
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env
      CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
      ${CCACHE_PROGRAM})
  message(STATUS "ccache: ${CCACHE_PROGRAM}")
endif()

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# LLVM's lld links a torch test binary in 0.1-0.3 s where GNU ld takes 1.5-2.2 s (measured on the
# 2-core AVX2 host); a build links about 100 binaries, twice in scripts/test.sh. GNU ld where the
# compiler cannot use lld.
include(CheckLinkerFlag)
check_linker_flag(CXX -fuse-ld=lld SMARTWAY_HAS_LLD)
if(SMARTWAY_HAS_LLD)
  add_link_options(-fuse-ld=lld)
endif()
if(SMARTWAY_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(SmartwayDeps)
include(SmartwayHelpers)

add_subdirectory(lib)
add_subdirectory(apps)
if(SMARTWAY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
