include(GoogleTest)

# Test support: temp folders, paths to build/bin and ../shared, running a binary.
add_library(smartway_testing STATIC testing/support.cpp)
target_include_directories(smartway_testing PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(smartway_testing PUBLIC GTest::gtest)

# One line per test file: tests/<layer>/<file>_test.cpp.
smartway_test(core/atomic_file DEPS smartway_core)
smartway_test(core/camera_rig DEPS smartway_core)
smartway_test(core/config DEPS smartway_core)
smartway_test(core/geometry DEPS smartway_core)
smartway_test(core/json_io DEPS smartway_core)
smartway_test(core/polar_grid DEPS smartway_core)
smartway_test(core/progress DEPS smartway_core)
smartway_test(core/run DEPS smartway_core)
smartway_test(sim/agent DEPS smartway_sim)
smartway_test(sim/apps DEPS smartway_core)
smartway_test(sim/house_generator DEPS smartway_sim)
smartway_test(sim/navmesh DEPS smartway_sim)
smartway_test(sim/renderer DEPS smartway_sim)
smartway_test(sim/scene DEPS smartway_sim)

if(SMARTWAY_BUILD_BENCH)
  add_subdirectory(bench)
endif()
